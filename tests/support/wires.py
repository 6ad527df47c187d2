"""Each protocol's packets as the virtual-servo tests speak them: instruction codes and encoders,
how a status packet carries its error, the error a servo answers for each kind of fault, and the
model the tests put on that protocol's bus."""

from __future__ import annotations

from dataclasses import dataclass
from types import ModuleType

from hal import protocol1, protocol2
from hal.control_table import ControlTable, control_table
from hal.packet_stream import ParsedPacket
from hal.register_roles import RegisterRoles, roles_for
from hal.virtual import VirtualBus

__all__ = ["BAUD", "WIRES", "Status", "Wire"]

BAUD = 1_000_000
Status = tuple[int, int, bytes]
"""A status packet as (servo ID, error, data)."""


@dataclass(frozen=True)
class Wire:
    """One protocol's packets, the model tested on it and the errors its servo answers."""

    model: str
    codes: ModuleType
    """hal.protocol1 or hal.protocol2: instruction codes, encoders, the packet parser."""
    address_bytes: int
    """Bytes of an address and of a length in READ and WRITE."""
    known_instructions: frozenset[int]
    """The instruction codes the virtual servo executes."""
    read_only: int
    """The error of a write to a read-only register (1.0: the range bit)."""
    range_error: int
    """The error of a read outside the table or a value outside a register's range."""
    goal_limit: int
    """The error of a goal outside the goal limits (1.0: the angle bit)."""
    instruction_error: int
    checksum_error: int
    """The error of a packet whose checksum (1.0) or CRC (2.0) is wrong."""

    @property
    def protocol(self) -> float:
        return 1.0 if self.codes is protocol1 else 2.0

    @property
    def table(self) -> ControlTable:
        return control_table(self.model)

    @property
    def roles(self) -> RegisterRoles:
        return roles_for(self.table)

    def is_known_error(self, error: int) -> bool:
        """Whether ``error`` is made of 1.0 error bits, or is a 2.0 error code (alert bit aside)."""
        if self.protocol == 1.0:
            return error & ~0x7F == 0
        return error & 0x7F <= protocol2.ACCESS_ERROR

    def status(self, parsed: ParsedPacket) -> Status:
        """A parsed status packet as (ID, error, data); its checksum or CRC must be right."""
        packet = parsed.packet
        assert parsed.checksum_ok
        if self.protocol == 1.0:  # the error goes where an instruction's code goes
            return packet.servo_id, packet.instruction, packet.params
        assert packet.instruction == protocol2.STATUS
        return packet.servo_id, packet.params[0], packet.params[1:]

    def ping_data(self) -> bytes:
        """A PING's status data: none (1.0), model number and firmware version (2.0)."""
        if self.protocol == 1.0:
            return b""
        firmware = self.table["firmware_version"].initial
        assert firmware is not None, f"{self.model}: no initial firmware version"
        return self.table.model_number.to_bytes(2, "little") + bytes([firmware])

    def number(self, value: int) -> bytes:
        """An address or a length as READ and WRITE carry it."""
        return value.to_bytes(self.address_bytes, "little")

    def answer(self, bus: VirtualBus, data: bytes, baud: int = BAUD) -> bytes:
        """Write ``data``, let 50 ms pass; the bytes the servos sent."""
        bus.write(data, baud)
        bus.wait(0.05)
        return bus.read(1_000_000)

    def replies(self, bus: VirtualBus, data: bytes, baud: int = BAUD) -> list[Status]:
        """:meth:`answer`'s status packets."""
        return [
            self.status(p)
            for p in self.codes.InstructionParser().feed(self.answer(bus, data, baud))
        ]

    def send(
        self, bus: VirtualBus, servo_id: int, code: int, params: bytes = b"", baud: int = BAUD
    ) -> list[Status]:
        """Send one instruction, let 50 ms pass; the status packets."""
        return self.replies(bus, self.codes.encode_instruction(servo_id, code, params), baud)

    def read(self, bus: VirtualBus, servo_id: int, name: str) -> tuple[int, int]:
        """(error, value) of a READ of register ``name``; value -1 without data."""
        register = self.table[name]
        params = self.number(register.address) + self.number(register.size)
        [(_, error, data)] = self.send(bus, servo_id, self.codes.READ, params)
        return error, int.from_bytes(data, "little", signed=register.signed) if data else -1

    def write_at(
        self, bus: VirtualBus, servo_id: int, address: int, data: bytes, code: int | None = None
    ) -> int:
        """The error of a WRITE (or instruction ``code``) of ``data`` at ``address``."""
        params = self.number(address) + data
        [(_, error, _)] = self.send(bus, servo_id, code or self.codes.WRITE, params)
        return error

    def write(
        self, bus: VirtualBus, servo_id: int, name: str, value: int, code: int | None = None
    ) -> int:
        """The error of a WRITE (or instruction ``code``) of ``value`` to register ``name``."""
        register = self.table[name]
        data = value.to_bytes(register.size, "little", signed=register.signed)
        return self.write_at(bus, servo_id, register.address, data, code)


WIRES = {
    1.0: Wire(
        model="MX-64",
        codes=protocol1,
        address_bytes=1,
        known_instructions=frozenset(protocol1.INSTRUCTION_NAMES),
        read_only=0x08,  # the error bits
        range_error=0x08,
        goal_limit=0x02,
        instruction_error=0x40,
        checksum_error=0x10,
    ),
    2.0: Wire(
        model="XM430-W350",
        codes=protocol2,
        address_bytes=2,
        known_instructions=frozenset(
            {
                protocol2.PING,
                protocol2.READ,
                protocol2.WRITE,
                protocol2.REG_WRITE,
                protocol2.ACTION,
                protocol2.FACTORY_RESET,
                protocol2.REBOOT,
                protocol2.SYNC_READ,
                protocol2.FAST_SYNC_READ,
                protocol2.SYNC_WRITE,
                protocol2.BULK_READ,
                protocol2.BULK_WRITE,
            }
        ),
        read_only=protocol2.ACCESS_ERROR,  # the error codes
        range_error=protocol2.DATA_RANGE_ERROR,
        goal_limit=protocol2.DATA_LIMIT_ERROR,
        instruction_error=protocol2.INSTRUCTION_ERROR,
        checksum_error=protocol2.CRC_ERROR,
    ),
}
