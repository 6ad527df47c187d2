"""Servo units: one home for every conversion between register values and SI units.

Both sides of the bus use these: the client drivers (:mod:`hal.servos`) to turn register values
into radians, rad/s and percent, and the virtual servos (:mod:`hal.virtual`) to turn the shaft's
state into register values and registers into a drive command. Per-model figures come from the
control table's :class:`~hal.control_table.ServoPhysics` (``ticks_per_revolution``,
``speed_unit_rpm``, ``no_load_speed_rpm``, ``stall_torque_nm``); the constants here are the
register encodings the MX series shares on Protocol 1.0 firmware, and Profile Velocity's cap on
Protocol 2.0 (:mod:`hal.register_roles` says which register plays which part on each).

Conventions, on the servo's **output shaft**:

- Angle: ``radians = ticks * 2*pi / ticks_per_revolution``. Tick 0 is shaft angle 0 and the angle
  grows counter-clockwise with the tick count (4096 ticks per turn on the MX: tick 2048 is pi).
- Speed: ``speed_unit_rpm`` rpm per register unit (0.114 on the MX); rad/s outside.
- Sign-magnitude registers (Present Speed, Present Load): a 10-bit magnitude, bit 10 set for
  clockwise. Decoded they are signed, counter-clockwise positive.
- Load: 0.1 % of the stall torque per unit, so stall torque reads 1000.
- Torque Limit and Max Torque: 1023 is 100 % of the stall torque.
- Moving Speed (joint mode): 1..1023 units cap the speed; 0 means no cap (the no-load speed).
- Voltage: 0.1 V per unit.
- Current (MX-64): ``4.5 mA * (value - 2048)``, positive and negative around 2048.
"""

from __future__ import annotations

import math

from hal.control_table import ServoPhysics

__all__ = [
    "CURRENT_UNIT_A",
    "CURRENT_ZERO",
    "DIRECTION_BIT",
    "LOAD_PERCENT_PER_UNIT",
    "LOAD_UNITS_AT_STALL",
    "MAGNITUDE_MASK",
    "MOVING_SPEED_MAX",
    "RPM_TO_RAD_S",
    "TORQUE_FULL_SCALE",
    "VOLTAGE_UNITS_PER_VOLT",
    "amperes_from_register",
    "decode_signed_magnitude",
    "encode_signed_magnitude",
    "load_percent_from_register",
    "moving_speed_limit",
    "profile_velocity_limit",
    "rad_s_to_register",
    "radians_to_ticks",
    "radians_to_ticks_exact",
    "register_from_volts",
    "register_to_rad_s",
    "rpm_to_rad_s",
    "ticks_to_radians",
    "torque_limit_to_nm",
    "volts_from_register",
]

RPM_TO_RAD_S = 2 * math.pi / 60
"""rad/s per rpm."""

DIRECTION_BIT = 0x400
"""Bit 10 of Present Speed and Present Load: set = clockwise."""

MAGNITUDE_MASK = 0x3FF
"""The magnitude bits of a sign-magnitude register (and of Moving Speed, whose bit 10 is the
direction in wheel mode): 0..1023."""

MOVING_SPEED_MAX = 1023
"""The highest Moving Speed (register units) in joint mode."""

TORQUE_FULL_SCALE = 1023
"""Torque Limit / Max Torque value of 100 % of the stall torque."""

LOAD_PERCENT_PER_UNIT = 0.1
"""Present Load: percent of the stall torque per register unit."""

LOAD_UNITS_AT_STALL = 1000
"""Present Load (register units) at the stall torque: 100 % / 0.1 % per unit."""

VOLTAGE_UNITS_PER_VOLT = 10
"""Present Voltage and the voltage limits count 0.1 V per unit."""

CURRENT_ZERO = 2048
"""The MX-64's Current register at zero current."""

CURRENT_UNIT_A = 0.0045
"""Amperes per unit of the MX-64's Current register (away from :data:`CURRENT_ZERO`)."""


def ticks_to_radians(ticks: float, ticks_per_revolution: int) -> float:
    """Shaft angle in radians of a position in ticks (``ticks * 2*pi / ticks_per_revolution``)."""
    return ticks * 2 * math.pi / ticks_per_revolution


def radians_to_ticks_exact(radians: float, ticks_per_revolution: int) -> float:
    """A shaft angle in radians as ticks, unrounded (no wrap-around, no range check)."""
    return radians * ticks_per_revolution / (2 * math.pi)


def radians_to_ticks(radians: float, ticks_per_revolution: int) -> int:
    """The nearest tick of a shaft angle in radians (no wrap-around, no range check)."""
    return round(radians_to_ticks_exact(radians, ticks_per_revolution))


def rpm_to_rad_s(rpm: float) -> float:
    """A speed in rpm as rad/s."""
    return rpm * RPM_TO_RAD_S


def register_to_rad_s(units: int, speed_unit_rpm: float) -> float:
    """Speed in rad/s of a speed in register units (signed units in, signed rad/s out)."""
    return units * speed_unit_rpm * RPM_TO_RAD_S


def rad_s_to_register(rad_s: float, speed_unit_rpm: float) -> int:
    """The nearest speed in register units of a speed in rad/s (signed in, signed out)."""
    return round(rad_s / (speed_unit_rpm * RPM_TO_RAD_S))


def decode_signed_magnitude(raw: int) -> int:
    """Present Speed / Load decoded: the magnitude, negative when bit 10 (clockwise) is set."""
    magnitude = raw & MAGNITUDE_MASK
    return -magnitude if raw & DIRECTION_BIT else magnitude


def encode_signed_magnitude(magnitude: float, clockwise: bool) -> int:
    """Present Speed / Load encoded: ``magnitude`` rounded and capped at 1023, bit 10 set for
    clockwise (never on a zero magnitude)."""
    value = min(round(magnitude), MAGNITUDE_MASK)
    return value | DIRECTION_BIT if clockwise and value else value


def load_percent_from_register(raw: int) -> float:
    """Present Load in signed percent of the stall torque (counter-clockwise positive)."""
    return decode_signed_magnitude(raw) * LOAD_PERCENT_PER_UNIT


def torque_limit_to_nm(
    torque_limit: int, stall_torque_nm: float, full_scale: int = TORQUE_FULL_SCALE
) -> float:
    """The torque cap (N*m) a Torque Limit value (0..1023) sets; ``full_scale`` is the value of
    100 % (1023 for Torque Limit; Protocol 2.0's Goal PWM uses its PWM Limit's maximum, 885)."""
    return torque_limit / full_scale * stall_torque_nm


def moving_speed_limit(moving_speed: int, physics: ServoPhysics) -> float:
    """The speed cap (rad/s) a Moving Speed register value sets in joint mode.

    Only the magnitude bits count; 0 means no cap, i.e. the no-load speed, which also caps any
    larger value.
    """
    return profile_velocity_limit(moving_speed & MAGNITUDE_MASK, physics)


def profile_velocity_limit(profile_velocity: int, physics: ServoPhysics) -> float:
    """The speed cap (rad/s) a Protocol 2.0 Profile Velocity value sets (all its bits count);
    0 means no cap, i.e. the no-load speed, which also caps any larger value."""
    no_load = physics.no_load_speed_rpm * RPM_TO_RAD_S
    if profile_velocity == 0:
        return no_load
    return min(profile_velocity * physics.speed_unit_rpm * RPM_TO_RAD_S, no_load)


def volts_from_register(raw: int) -> float:
    """Present Voltage (or a voltage limit) in volts."""
    return raw / VOLTAGE_UNITS_PER_VOLT


def register_from_volts(volts: float) -> int:
    """The nearest voltage register value (0.1 V units, not clamped) of ``volts``."""
    return round(volts * VOLTAGE_UNITS_PER_VOLT)


def amperes_from_register(raw: int) -> float:
    """The MX-64's Current register in amperes: ``4.5 mA * (raw - 2048)``."""
    return (raw - CURRENT_ZERO) * CURRENT_UNIT_A
