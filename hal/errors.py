"""Every error the HAL raises on purpose, under one root, :class:`HalError`.

Leaves also inherit the matching built-in exception, so a caller may catch either
``BusTimeoutError`` or plain ``TimeoutError``. Messages say what happened (which servo, port,
baud rate, register) and what to check; they name no command of any application built on the
HAL, which adds its own advice (``nicu_arm.errors`` is the application's side).
"""

from __future__ import annotations

from typing import ClassVar

__all__ = [
    "SERVO_ERRORS",
    "AccessError",
    "AngleLimitError",
    "BusError",
    "BusTimeoutError",
    "ChecksumError",
    "ConfigError",
    "DataLengthError",
    "DataLimitError",
    "DataRangeError",
    "HalError",
    "HardwareAlertError",
    "InputVoltageError",
    "InstructionError",
    "NotConnectedError",
    "OverheatingError",
    "OverloadError",
    "ProtocolError",
    "RangeError",
    "RegisterAccessError",
    "ResultFailError",
    "ServoChecksumError",
    "ServoError",
    "StatusReturnLevelError",
    "WrongModelError",
    "describe_error_bits",
    "describe_hardware_error",
    "servo_error_from_bits",
]


class HalError(Exception):
    """Base of every error the HAL raises on purpose."""


class ConfigError(HalError, ValueError):
    """A YAML file (control table, robot config, calibration) is malformed.

    ``path`` is the file, ``field`` the dotted location of the bad entry inside it.
    """

    def __init__(self, path: str, field: str, problem: str) -> None:
        self.path = path
        self.field = field
        self.problem = problem
        super().__init__(f"{path}: {field}: {problem}")


class NotConnectedError(HalError, ConnectionError):
    """The port cannot be opened, or was used after it was closed."""


class BusError(HalError):
    """A transaction on the Dynamixel bus failed."""


class BusTimeoutError(BusError, TimeoutError):
    """No (complete) status packet arrived before the packet timeout."""


class StatusReturnLevelError(BusTimeoutError):
    """A servo answers PING but not READ: its Status Return Level is 0, so nothing of it can be
    read (the servo still executes writes)."""


class ProtocolError(BusError, ValueError):
    """A status packet arrived but is malformed (wrong ID, wrong length, bad header)."""


class ChecksumError(ProtocolError):
    """A status packet arrived whose checksum does not match: the reply was corrupted."""


class RegisterAccessError(HalError, ValueError):
    """A write was refused before sending: read-only register, value outside its valid range, or
    servos on one group write whose models disagree on the register's address or size."""


class WrongModelError(HalError, ValueError):
    """The servo at an ID reports another model number than the configuration expects."""


class ServoError(BusError):
    """The servo answered with one or more error bits set in its status packet.

    ``servo_id`` is the servo's ID and ``bits`` the raw error byte (Protocol 1.0) or error field
    (Protocol 2.0). ``names`` says what the byte means (default: the 1.0 bits' names), ``advice``
    replaces the class's advice.
    """

    bit: ClassVar[int] = 0xFF
    meaning: ClassVar[str] = "servo error"
    advice: str = "check the servo and its configuration"

    def __init__(
        self,
        servo_id: int,
        bits: int,
        context: str = "",
        *,
        names: list[str] | None = None,
        advice: str | None = None,
    ) -> None:
        self.servo_id = servo_id
        self.bits = bits
        self.names = describe_error_bits(bits) if names is None else names
        if advice is not None:
            self.advice = advice
        described = ", ".join(self.names) or "no error bit"
        where = f" during {context}" if context else ""
        super().__init__(
            f"servo {servo_id} reported {described} (error byte 0x{bits:02X}){where}: {self.advice}"
        )


class InputVoltageError(ServoError):
    """Bit 0: the supply voltage is outside the Min/Max Voltage Limit."""


class AngleLimitError(ServoError):
    """Bit 1: Goal Position was outside the CW/CCW Angle Limits and was not taken."""


class OverheatingError(ServoError):
    """Bit 2: the internal temperature is above the Temperature Limit."""


class RangeError(ServoError):
    """Bit 3: a value or address outside the valid range (or a write to a read-only register)."""


class ServoChecksumError(ServoError):
    """Bit 4: the servo received an instruction packet with a wrong checksum."""


class OverloadError(ServoError):
    """Bit 5: the load cannot be controlled with the set Torque Limit."""


class InstructionError(ServoError):
    """Bit 6: an undefined instruction, or ACTION without a registered REG_WRITE."""


class ResultFailError(ServoError):
    """Protocol 2.0 code 1: the servo could not carry out the instruction (here: Torque Enable
    while a hardware error is latched)."""


class DataRangeError(ServoError):
    """Protocol 2.0 code 4: a value outside the register's range, or an address outside the
    control table."""


class DataLengthError(ServoError):
    """Protocol 2.0 code 5: the data does not cover whole registers."""


class DataLimitError(ServoError):
    """Protocol 2.0 code 6: Goal Position outside Min / Max Position Limit; not taken."""


class AccessError(ServoError):
    """Protocol 2.0 code 7: a read-only register written, or EEPROM written with torque on."""


class HardwareAlertError(ServoError):
    """Protocol 2.0 bit 7 with a Hardware Error Status cause other than voltage, heat, load
    (encoder, electrical shock)."""


SERVO_ERRORS: tuple[tuple[type[ServoError], int, str, str], ...] = (
    # class, its bit in Protocol 1.0's error byte (0: a 2.0 result code only), what it means,
    # what to do; the 1.0 bits most serious first (the first bit set names the exception)
    (
        OverloadError,
        0x20,
        "overload error",
        "torque is off; remove the obstruction, then write a non-zero Torque Limit",
    ),
    (
        OverheatingError,
        0x04,
        "overheating error",
        "torque is off; let the servo cool down and reduce its load before re-enabling",
    ),
    (
        InputVoltageError,
        0x01,
        "input voltage error",
        "check the power supply against the servo's Min/Max Voltage Limit",
    ),
    (
        AngleLimitError,
        0x02,
        "angle limit error",
        "the goal lies outside the servo's CW/CCW Angle Limits; command a goal inside them",
    ),
    (
        RangeError,
        0x08,
        "range error",
        "the instruction used an address or value outside the control table's valid range",
    ),
    (
        ServoChecksumError,
        0x10,
        "checksum error",
        "the servo received a corrupted packet; check cabling and baud rate",
    ),
    (
        InstructionError,
        0x40,
        "instruction error",
        "the servo did not understand the instruction (ACTION without REG_WRITE?)",
    ),
    (
        ResultFailError,
        0,
        "result fail",
        "the servo could not do it; if it reports a hardware alert, reboot it first",
    ),
    (
        DataRangeError,
        0,
        "data range error",
        "the instruction used an address or value outside the control table's valid range",
    ),
    (
        DataLengthError,
        0,
        "data length error",
        "write whole registers (check the data length for the address)",
    ),
    (
        DataLimitError,
        0,
        "data limit error",
        "the goal lies outside the servo's Min/Max Position Limit; command a goal inside them",
    ),
    (
        AccessError,
        0,
        "access error",
        "EEPROM is written only with torque off, and read-only registers not at all",
    ),
    (HardwareAlertError, 0, "hardware alert", "torque is off; check the servo, then reboot it"),
)
"""Every servo error: one row each, the one home of its bit, meaning and advice."""

for _cls, _bit, _meaning, _advice in SERVO_ERRORS:
    _cls.bit, _cls.meaning, _cls.advice = _bit, _meaning, _advice

_HARDWARE_ERROR_NAMES = {
    0x01: "input voltage error",
    0x04: "overheating error",
    0x08: "motor encoder error",
    0x10: "electrical shock error",
    0x20: "overload error",
}


def describe_hardware_error(status: int) -> list[str]:
    """Names of the bits set in Protocol 2.0's Hardware Error Status."""
    return [name for bit, name in _HARDWARE_ERROR_NAMES.items() if status & bit]


_BY_SEVERITY = tuple(cls for cls, bit, _, _ in SERVO_ERRORS if bit)
"""The Protocol 1.0 error bits' classes, most serious first."""


def describe_error_bits(bits: int) -> list[str]:
    """Human-readable names of the error bits set in a Protocol 1.0 error byte."""
    return [cls.meaning for cls in sorted(_BY_SEVERITY, key=lambda c: c.bit) if bits & cls.bit]


def servo_error_from_bits(servo_id: int, bits: int, context: str = "") -> ServoError:
    """The exception for a status error byte: the class of its most serious bit.

    The returned exception carries all bits in ``bits``; callers that care about several bits
    inspect it rather than the class.
    """
    for cls in _BY_SEVERITY:
        if bits & cls.bit:
            return cls(servo_id, bits, context)
    return ServoError(servo_id, bits, context)
