"""What the bus tests share: each protocol's facts, buses of virtual servos, replies made
wrong on purpose (tests/hal/test_bus.py and test_bus_by_protocol.py)."""

from __future__ import annotations

import dataclasses
from types import ModuleType

from hal import protocol1 as p1
from hal import protocol2 as p2
from hal.baud import baudrate_from_register
from hal.bus import Bus
from hal.control_table import ControlTable, control_table
from hal.errors import (
    AngleLimitError,
    InputVoltageError,
    InstructionError,
    OverheatingError,
    OverloadError,
    RangeError,
    ServoChecksumError,
)
from hal.register_roles import RegisterRoles, roles_for
from hal.virtual import ScheduledReply, VirtualBus, VirtualServo, checksum
from hal.virtual.port import VirtualPortHandler

MX64 = control_table("MX-64")
MX28 = control_table("MX-28")
XM = control_table("XM430-W350")
BAUD = 1_000_000
ERROR_CLASSES = [
    InputVoltageError,
    AngleLimitError,
    OverheatingError,
    RangeError,
    ServoChecksumError,
    OverloadError,
    InstructionError,
]


@dataclasses.dataclass(frozen=True)
class Facts:
    """What the tests over both protocols use on one of them."""

    big: str
    """The model of servo 11 (and 12, 13)."""
    small: str
    """The model of servo 15."""
    robot: str
    """A robot whose servos speak this protocol."""
    signed: str
    """A signed register of ``big``."""
    codes: ModuleType
    """hal.protocol1 or hal.protocol2."""
    named: str
    """How the bus's messages name the protocol after the baud rate."""
    factory_baud: int
    """The baud rate (bps) a FACTORY_RESET sets: register 34 (57,143 bps) on 1.0, 57,600 on 2.0."""

    @property
    def table(self) -> ControlTable:
        return control_table(self.big)

    @property
    def roles(self) -> RegisterRoles:
        return roles_for(self.table)


FACTS = {
    1.0: Facts("MX-64", "MX-28", "nicu", "multi_turn_offset", p1, "", baudrate_from_register(34)),
    2.0: Facts(
        "MX-64(2.0)", "MX-28(2.0)", "nicu-mx2", "homing_offset", p2, ", Protocol 2.0", 57_600
    ),
}


class CountingPort(VirtualPortHandler):
    """A virtual port that counts the instruction packets written to it."""

    def __init__(self, bus: VirtualBus) -> None:
        super().__init__(bus)
        self.packets = 0

    def writePort(self, packet: bytes | list[int]) -> int:  # noqa: N802 (SDK name)
        self.packets += 1
        return super().writePort(packet)


def make_bus(
    *servos: VirtualServo, retries: int = 3, protocol: float = 1.0
) -> tuple[Bus, VirtualBus, CountingPort]:
    virtual = VirtualBus(list(servos))
    port = CountingPort(virtual)
    return Bus(port, BAUD, retries=retries, protocol=protocol), virtual, port


def servo(model: str = "MX-64", servo_id: int = 11) -> VirtualServo:
    return VirtualServo(model, servo_id=servo_id, baudrate=BAUD, overrides={"return_delay_time": 0})


def facts_bus(
    protocol: float, *ids: int, retries: int = 3
) -> tuple[Facts, Bus, VirtualBus, CountingPort]:
    """A bus of ``protocol`` with its big model at ``ids`` (servo 15: its small model)."""
    facts = FACTS[protocol]
    servos = [servo(facts.small if i == 15 else facts.big, i) for i in ids]
    return facts, *make_bus(*servos, retries=retries, protocol=protocol)


def with_status(
    reply: ScheduledReply, error: int | None = None, flip: int | None = None, cut: int | None = None
) -> ScheduledReply:
    """A copy of a 1.0 ``reply`` with another error byte, a flipped byte or only its first bytes."""
    data = bytearray(reply.data)
    if error is not None:
        data[4] = error
        data[-1] = checksum(bytes(data[2:-1]))
    if flip is not None:
        data[flip] ^= 0x01
    if cut is not None:
        data = data[:cut]
    return dataclasses.replace(reply, data=bytes(data))


def with_error(reply: ScheduledReply, error: int) -> ScheduledReply:
    """A copy of a 2.0 status packet with another error field (CRC recomputed)."""
    packet = p2.InstructionParser().feed(reply.data)[0].packet
    data = p2.encode_status(packet.servo_id, error, packet.params[1:])
    return dataclasses.replace(reply, data=data)


def flipped(reply: ScheduledReply, at: int) -> ScheduledReply:
    """A copy of ``reply`` with byte ``at`` (negative: from the end) flipped."""
    data = bytearray(reply.data)
    data[at] ^= 0x01
    return dataclasses.replace(reply, data=bytes(data))


def cut(reply: ScheduledReply, keep: int) -> ScheduledReply:
    """A copy of ``reply`` with only its first ``keep`` bytes."""
    return dataclasses.replace(reply, data=reply.data[:keep])
