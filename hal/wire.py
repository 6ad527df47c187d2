"""What a bus transaction looks like on each protocol: packet layout, status parsing, errors.

:class:`hal.bus.Bus` runs the same transactions (with the same lock, retries and fault counts) on
both protocols; a :class:`Wire` gives it the protocol's ``dynamixel_sdk`` packet handler, how an
instruction packet is laid out for that handler, where a status packet keeps its ID, error and
data, and which exception an error byte means.

Protocol 1.0: ``Protocol1PacketHandler``; error byte bits
(:func:`hal.errors.servo_error_from_bits`).

Protocol 2.0: :class:`StuffingProtocol2PacketHandler`, the SDK's handler with its transmit
stuffing repaired: dynamixel-sdk 4.1.0's ``txPacket`` ignores the list ``addStuffing`` returns
when stuffing lengthens the packet, so a body containing ``FF FF FD`` went out unstuffed (a test
keeps watching upstream). The error field's low 7 bits are a code
(:data:`PROTOCOL2_ERROR_CLASSES`); bit 7 is the hardware alert, whose cause the bus reads from
Hardware Error Status (:data:`HARDWARE_ERROR_STATUS_ADDRESS`, the same on every 2.0 model).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from dynamixel_sdk import (
    GroupBulkRead,
    PacketHandler,
    Protocol1PacketHandler,
    Protocol2PacketHandler,
)

from hal import protocol1, protocol2
from hal.errors import (
    AccessError,
    DataLengthError,
    DataLimitError,
    DataRangeError,
    HardwareAlertError,
    InputVoltageError,
    InstructionError,
    OverheatingError,
    OverloadError,
    ResultFailError,
    ServoChecksumError,
    ServoError,
    describe_hardware_error,
    servo_error_from_bits,
)

__all__ = [
    "HARDWARE_ERROR_STATUS_ADDRESS",
    "PROTOCOL2_ERROR_CLASSES",
    "PROTOCOLS",
    "Protocol1Wire",
    "Protocol2Wire",
    "StuffingProtocol2PacketHandler",
    "Wire",
    "wire_for",
]

PROTOCOLS = (1.0, 2.0)
"""The protocols a bus speaks."""

HARDWARE_ERROR_STATUS_ADDRESS = 70
"""Hardware Error Status (1 byte) on every Protocol 2.0 model (tests check the tables)."""

PROTOCOL2_ERROR_CLASSES: dict[int, type[ServoError]] = {
    protocol2.RESULT_FAIL: ResultFailError,
    protocol2.INSTRUCTION_ERROR: InstructionError,
    protocol2.CRC_ERROR: ServoChecksumError,
    protocol2.DATA_RANGE_ERROR: DataRangeError,
    protocol2.DATA_LENGTH_ERROR: DataLengthError,
    protocol2.DATA_LIMIT_ERROR: DataLimitError,
    protocol2.ACCESS_ERROR: AccessError,
}
"""The exception of each code in a 2.0 status packet's error field (low 7 bits)."""

_ALERT_ADVICE = (
    "the servo shut down (torque off, Hardware Error Status latched); remove the cause, then "
    "reboot the servo or power-cycle it"
)
# hardware alert causes, most serious first (bits of Hardware Error Status)
_ALERT_CLASSES: tuple[type[ServoError], ...] = (OverloadError, OverheatingError, InputVoltageError)


class StuffingProtocol2PacketHandler(Protocol2PacketHandler):  # type: ignore[misc]
    """``Protocol2PacketHandler`` whose transmitted packets carry their byte stuffing."""

    def addStuffing(self, packet: list[int]) -> list[int]:  # noqa: N802 (SDK name)
        stuffed: list[int] = super().addStuffing(packet)
        if stuffed is not packet:
            packet[:] = stuffed  # txPacket goes on with the list it passed in
        return packet


class Wire:
    """One protocol's packet layout for :class:`hal.bus.Bus` (see the module docstring)."""

    protocol: float
    instruction_names: dict[int, str]
    firmware_address: int
    """Address of Firmware Version."""
    ping_data_length: int
    """Data bytes in a PING's status packet."""
    factory_reset_params: tuple[int, ...]
    """FACTORY_RESET's parameters: reset everything."""

    def __init__(self) -> None:
        self.handler: PacketHandler = self._make_handler()
        self._bulk_params: dict[tuple[tuple[int, tuple[int, int]], ...], list[int]] = {}

    def _make_handler(self) -> Any:
        raise NotImplementedError

    def instruction_packet(
        self, servo_id: int, instruction: int, params: Sequence[int]
    ) -> list[int]:
        """The packet list the handler's ``txPacket`` / ``txRxPacket`` take (it fills in the
        header and the check)."""
        raise NotImplementedError

    def read_params(self, address: int, length: int) -> list[int]:
        raise NotImplementedError

    def write_params(self, address: int, data: bytes) -> list[int]:
        raise NotImplementedError

    def receive(self, port: Any) -> tuple[list[int], int]:
        """The next status packet on ``port`` and the SDK's result (the handler's rxPacket)."""
        raise NotImplementedError

    def sender(self, rxpacket: Sequence[int]) -> int:
        """The ID of a status packet."""
        raise NotImplementedError

    def status(self, rxpacket: Sequence[int]) -> tuple[int, bytes]:
        """``(error byte, data)`` of a status packet the handler accepted."""
        raise NotImplementedError

    def is_complete(self, rxpacket: Sequence[int] | None) -> bool:
        """Whether ``rxpacket`` holds a whole status packet (so a failure was its check)."""
        raise NotImplementedError

    def needs_hardware_status(self, error: int) -> bool:
        """Whether the error byte's cause is in Hardware Error Status (the 2.0 alert alone)."""
        return False

    def group_read_name(self, spans: Mapping[int, tuple[int, int]]) -> str:
        """The instruction a group read of ``spans`` (``{id: (address, length)}``) uses."""
        return "BULK_READ"

    def send_group_read(
        self, port: Any, spans: Mapping[int, tuple[int, int]], *, fast: bool = False
    ) -> int:
        """Send the group read of ``spans`` in request order; the SDK's result. ``fast``: a
        FAST_SYNC_READ (Protocol 2.0, when :meth:`group_read_name` is SYNC_READ)."""
        raise NotImplementedError

    def receive_fast(self, port: Any) -> tuple[list[int], int]:
        """The fast status packet answering a FAST_SYNC_READ, and the SDK's result."""
        raise ValueError(f"Protocol {self.protocol:.1f} has no fast reads")

    def fast_segments(
        self, rxpacket: Sequence[int], length: int, count: int
    ) -> list[tuple[int, int, bytes]] | None:
        """``(ID, error, data)`` per servo of a fast status packet, or None if malformed."""
        raise ValueError(f"Protocol {self.protocol:.1f} has no fast reads")

    def _bulk_read_param(self, port: Any, spans: Mapping[int, tuple[int, int]]) -> list[int]:
        """The SDK's BULK_READ parameters for ``spans``; cached (a client repeats its reads)."""
        key = tuple(spans.items())
        param = self._bulk_params.get(key)
        if param is None:
            group = GroupBulkRead(port, self.handler)
            for servo_id, (start, length) in spans.items():
                group.addParam(servo_id, start, length)
            group.makeParam()
            param = list(group.param)
            if len(self._bulk_params) >= 64:
                self._bulk_params.clear()
            self._bulk_params[key] = param
        return list(param)

    def servo_error(
        self, servo_id: int, error: int, context: str, hardware_status: int | None = None
    ) -> ServoError:
        """The exception of a non-zero error byte (``hardware_status``: the alert's cause)."""
        raise NotImplementedError


class Protocol1Wire(Wire):
    """Protocol 1.0: ``FF FF ID LEN INST/ERR PARAMS CHK``."""

    protocol = 1.0
    instruction_names = protocol1.INSTRUCTION_NAMES
    firmware_address = 2
    ping_data_length = 0
    factory_reset_params: tuple[int, ...] = ()

    def send_group_read(
        self, port: Any, spans: Mapping[int, tuple[int, int]], *, fast: bool = False
    ) -> int:
        # GroupBulkRead.txPacket of dynamixel-sdk 4.1.0 passes bulkReadTx a fourth argument
        # (TypeError on 1.0): send its parameters with the 3-argument call instead
        param = self._bulk_read_param(port, spans)
        return int(self.handler.bulkReadTx(port, param, 3 * len(spans)))

    def _make_handler(self) -> Any:
        return Protocol1PacketHandler()

    def instruction_packet(
        self, servo_id: int, instruction: int, params: Sequence[int]
    ) -> list[int]:
        return [0, 0, servo_id, len(params) + 2, instruction, *params, 0]

    def read_params(self, address: int, length: int) -> list[int]:
        return [address, length]

    def receive(self, port: Any) -> tuple[list[int], int]:
        rxpacket, result = self.handler.rxPacket(port)
        return rxpacket, int(result)

    def write_params(self, address: int, data: bytes) -> list[int]:
        return [address, *data]

    def sender(self, rxpacket: Sequence[int]) -> int:
        return int(rxpacket[2])

    def status(self, rxpacket: Sequence[int]) -> tuple[int, bytes]:
        return int(rxpacket[4]), bytes(rxpacket[5 : 5 + rxpacket[3] - 2])

    def is_complete(self, rxpacket: Sequence[int] | None) -> bool:
        packet = list(rxpacket or [])
        return len(packet) >= 6 and packet[0] == packet[1] == 0xFF and len(packet) >= packet[3] + 4

    def servo_error(
        self, servo_id: int, error: int, context: str, hardware_status: int | None = None
    ) -> ServoError:
        return servo_error_from_bits(servo_id, error, context)


def _word(value: int) -> list[int]:
    return [value & 0xFF, value >> 8 & 0xFF]


class Protocol2Wire(Wire):
    """Protocol 2.0: ``FF FF FD 00 ID LEN_L LEN_H INST PARAMS CRC_L CRC_H``; status INST 0x55,
    then the error field."""

    protocol = 2.0
    instruction_names = protocol2.INSTRUCTION_NAMES
    firmware_address = 6
    ping_data_length = 3  # model number (2 bytes) and firmware
    factory_reset_params = (0xFF,)

    def group_read_name(self, spans: Mapping[int, tuple[int, int]]) -> str:
        return "SYNC_READ" if len(set(spans.values())) == 1 else "BULK_READ"

    def send_group_read(
        self, port: Any, spans: Mapping[int, tuple[int, int]], *, fast: bool = False
    ) -> int:
        if self.group_read_name(spans) == "SYNC_READ":
            (address, length), ids = next(iter(spans.values())), list(spans)
            return int(self.handler.syncReadTx(port, address, length, ids, len(ids), fast))
        param = self._bulk_read_param(port, spans)
        return int(self.handler.bulkReadTx(port, param, 5 * len(spans), False))

    def _make_handler(self) -> Any:
        return StuffingProtocol2PacketHandler()

    def instruction_packet(
        self, servo_id: int, instruction: int, params: Sequence[int]
    ) -> list[int]:
        length = len(params) + 3
        return [0, 0, 0, 0, servo_id, *_word(length), instruction, *params, 0, 0]

    def read_params(self, address: int, length: int) -> list[int]:
        return [*_word(address), *_word(length)]

    def receive(self, port: Any) -> tuple[list[int], int]:
        rxpacket, result = self.handler.rxPacket(port, False)  # False: not a fast read
        return rxpacket, int(result)

    def write_params(self, address: int, data: bytes) -> list[int]:
        return [*_word(address), *data]

    def sender(self, rxpacket: Sequence[int]) -> int:
        return int(rxpacket[4])

    def status(self, rxpacket: Sequence[int]) -> tuple[int, bytes]:
        length = rxpacket[5] | rxpacket[6] << 8
        return int(rxpacket[8]), bytes(rxpacket[9 : 9 + length - 4])

    def is_complete(self, rxpacket: Sequence[int] | None) -> bool:
        packet = list(rxpacket or [])
        if len(packet) < 11 or packet[:4] != [0xFF, 0xFF, 0xFD, 0x00]:
            return False
        return len(packet) >= (packet[5] | packet[6] << 8) + 7

    def needs_hardware_status(self, error: int) -> bool:
        return error == protocol2.ALERT_BIT

    def receive_fast(self, port: Any) -> tuple[list[int], int]:
        rxpacket, result = self.handler.rxPacket(port, True)  # True: one packet, unstuffed
        return rxpacket, int(result)

    def fast_segments(
        self, rxpacket: Sequence[int], length: int, count: int
    ) -> list[tuple[int, int, bytes]] | None:
        if len(rxpacket) < 8 or rxpacket[4] != protocol2.BROADCAST_ID:
            return None
        return protocol2.fast_status_segments(list(rxpacket[8:]), length, count)

    def servo_error(
        self, servo_id: int, error: int, context: str, hardware_status: int | None = None
    ) -> ServoError:
        code = error & ~protocol2.ALERT_BIT
        alert = bool(error & protocol2.ALERT_BIT)
        names = []
        cls: type[ServoError] = ServoError
        if code:
            cls = PROTOCOL2_ERROR_CLASSES.get(code, ServoError)
            names.append(cls.meaning if cls is not ServoError else f"error code {code}")
        if alert:
            status = hardware_status or 0
            causes = describe_hardware_error(status)
            names.append("hardware alert" + (f" ({', '.join(causes)})" if causes else ""))
            if not code:
                cls = next((c for c in _ALERT_CLASSES if status & c.bit), HardwareAlertError)
                return cls(servo_id, error, context, names=names, advice=_ALERT_ADVICE)
        return cls(servo_id, error, context, names=names)


def wire_for(protocol: float) -> Wire:
    """A new :class:`Wire` of ``protocol`` (1.0 or 2.0); ``ValueError`` for any other."""
    if protocol == 1.0:
        return Protocol1Wire()
    if protocol == 2.0:
        return Protocol2Wire()
    raise ValueError(f"Protocol {protocol} is not supported; expected 1.0 or 2.0")
