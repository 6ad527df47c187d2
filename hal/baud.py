"""The Baud Rate register of Dynamixel servos: value <-> bps, per protocol.

Protocol 1.0 (MX, address 4): bps = 2,000,000 / (value + 1) for 0..249; 250 = 2.25 M,
251 = 2.5 M, 252 = 3 M. Protocol 2.0 (address 8): 0 = 9,600, 1 = 57,600, 2 = 115,200, 3 = 1 M,
4 = 2 M, 5 = 3 M, 6 = 4 M, 7 = 4.5 M. A UART reads bytes sent within ``BAUD_TOLERANCE`` of its
own rate. Shared by the client (``configure``) and the virtual servos.
"""

from __future__ import annotations

__all__ = [
    "BAUD_TOLERANCE",
    "SUPPORTED_BAUDRATES",
    "baud_matches",
    "baudrate_from_register",
    "register_from_baudrate",
]

BAUD_TOLERANCE = 0.03
"""Relative baud-rate mismatch (3 %) up to which a UART still reads the bytes."""

SUPPORTED_BAUDRATES: tuple[int, ...] = (
    9600,
    19200,
    38400,
    57600,
    115200,
    230400,
    460800,
    500000,
    576000,
    921600,
    1000000,
    1152000,
    2000000,
    2500000,
    3000000,
    3500000,
    4000000,
)
"""The line speeds (bps) a serial port is set to: the list ``dynamixel_sdk.PortHandler`` takes."""

_SPECIAL_BAUDS = {250: 2_250_000, 251: 2_500_000, 252: 3_000_000}
_PROTOCOL2_BAUDS = (9600, 57600, 115200, 1_000_000, 2_000_000, 3_000_000, 4_000_000, 4_500_000)


def baudrate_from_register(value: int, protocol: float = 1.0) -> int:
    """Bits per second of a Baud Rate register value (0..252 on 1.0, 0..7 on 2.0)."""
    if protocol == 2.0:
        if 0 <= value < len(_PROTOCOL2_BAUDS):
            return _PROTOCOL2_BAUDS[value]
        raise ValueError(f"Protocol 2.0 Baud Rate register value must be 0..7, got {value}")
    if value in _SPECIAL_BAUDS:
        return _SPECIAL_BAUDS[value]
    if 0 <= value <= 249:
        return round(2_000_000 / (value + 1))
    raise ValueError(f"Baud Rate register value must be 0..252, got {value}")


def baud_matches(actual: float, nominal: float) -> bool:
    """Whether a UART at ``actual`` bps reads bytes sent at ``nominal`` bps."""
    return abs(actual - nominal) <= BAUD_TOLERANCE * nominal


def register_from_baudrate(bps: int, protocol: float = 1.0) -> int:
    """The Baud Rate register value closest to ``bps``; ValueError if none is within 3 %."""
    values = range(len(_PROTOCOL2_BAUDS)) if protocol == 2.0 else range(253)
    best = min(values, key=lambda v: abs(baudrate_from_register(v, protocol) - bps))
    if not baud_matches(baudrate_from_register(best, protocol), bps):
        raise ValueError(f"no Dynamixel baud rate is within 3 % of {bps} bps")
    return best
