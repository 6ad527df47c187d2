"""What each register *does*, per memory layout: the one map from a role to a register name.

Protocol 1.0 MX servos and Protocol 2.0 servos (MX(2.0) firmware, X series) drive and report the
same things under other names, sizes and encodings. :class:`RegisterRoles` names, for one control
table, the register that plays each role, and converts the values whose encoding differs. Both
sides use it: the virtual firmware (:mod:`hal.virtual.firmware`) to run one set of dynamics on
either layout, and the drivers and the arm to speak of "the speed cap" or "the load" without
knowing the protocol.

Roles and their registers (1.0 | 2.0):

- speed cap: Moving Speed (0.114 rpm, 0..1023 in joint mode) | Profile Velocity (0.229 rpm);
  0 means no cap (the no-load speed) on both, and the no-load speed caps any larger value.
- torque cap: Torque Limit (1023 = 100 % of the stall torque), copied from Max Torque at power-on
  | Goal PWM (its PWM Limit's maximum, 885, = 100 %), copied from PWM Limit at power-on. The
  simulator takes the PWM share as the share of the stall torque; on current-reporting 2.0
  models Current Limit (EEPROM) caps it too, as its share of the Current Limit's maximum.
- goal limits: CW / CCW Angle Limit | Min / Max Position Limit (position mode only).
- Present Speed: sign-magnitude (bit 10 clockwise) | Present Velocity, signed, 4 bytes.
- Present Load: sign-magnitude, 0.1 % of the stall torque | Present Load, signed 0.1 % (MX-28(2.0),
  XL430), or Present Current, signed, in the model's current unit (MX-64(2.0), XM430, XL330). The
  current at stall torque is not among the published figures; the simulator and the drivers
  both take the Current Limit's maximum as the current at 100 % load, so load percentages agree
  between them (on real current-reporting servos they are a share of that maximum).
- Present Voltage (1 byte) | Present Input Voltage (2 bytes); both 0.1 V.
- position gains: P, I, D (Kp = P/8, Ki = I*1000/2048, Kd = D*4/1000) | Position P, I, D Gain
  (Kp = P/128, Ki = I/65536, Kd = D/16); :meth:`RegisterRoles.drive_gains` gives the 1.0 values
  the motor model is written in.
- EEPROM writes: refused while Lock = 1 (1.0) | while Torque Enable = 1 (2.0).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

from hal.control_table import ControlTable, ServoPhysics
from hal.units import (
    LOAD_UNITS_AT_STALL,
    decode_signed_magnitude,
    encode_signed_magnitude,
    moving_speed_limit,
    profile_velocity_limit,
    torque_limit_to_nm,
)

__all__ = ["POSITION_MODE", "RegisterRoles", "roles_for"]

POSITION_MODE = 3
"""Operating Mode (Protocol 2.0) of position control within one turn: the mode learning needs."""

# Protocol 2.0 position gains in the 1.0 firmware's register units: Kp = P/128 against P/8,
# Ki = I/65536 against I*1000/2048, Kd = D/16 against D*4/1000.
_P_TO_1 = 8 / 128
_I_TO_1 = 2048 / (1000 * 65536)
_D_TO_1 = 1000 / (4 * 16)


@dataclass(frozen=True)
class RegisterRoles:
    """The registers of one control table by role (see the module docstring)."""

    protocol: float
    speed_cap: str
    torque_cap: str
    torque_cap_at_power_on: str
    """The EEPROM register whose value the torque cap takes at power-on."""
    torque_full_scale: int
    """The torque cap value of 100 % of the stall torque."""
    goal_low: str
    goal_high: str
    present_speed: str
    present_load: str
    load_units_at_stall: int
    """Present Load / Current value at the stall torque."""
    present_voltage: str
    current_limit: str | None
    """The register that also caps the torque (Current Limit on current-reporting 2.0 models)."""
    registered: str
    gains: tuple[str, str, str]
    """P, I, D gain registers."""
    sign_magnitude: bool
    """Present Speed and Load are sign-magnitude (1.0) rather than two's complement (2.0)."""

    @property
    def eeprom_locked_by_torque(self) -> bool:
        """Whether EEPROM writes are refused while Torque Enable = 1 (Protocol 2.0)."""
        return self.protocol == 2.0

    @property
    def has_operating_mode(self) -> bool:
        """Whether the layout has an Operating Mode register (Protocol 2.0)."""
        return self.protocol == 2.0

    def speed_cap_rad_s(self, value: int, physics: ServoPhysics) -> float:
        """The speed cap (rad/s) a speed-cap register value sets; 0: the no-load speed."""
        if self.sign_magnitude:
            return moving_speed_limit(value, physics)
        return profile_velocity_limit(abs(value), physics)

    def torque_cap_nm(
        self, value: int, stall_torque_nm: float, current_limit: int | None = None
    ) -> float:
        """The torque cap (N*m) a torque-cap register value sets (Goal PWM's sign ignored),
        and with ``current_limit`` (the Current Limit register) no more than it allows."""
        cap = torque_limit_to_nm(abs(value), stall_torque_nm, self.torque_full_scale)
        if current_limit is None:
            return cap
        return min(cap, current_limit / self.load_units_at_stall * stall_torque_nm)

    def encode_speed(self, units: float) -> int:
        """Present Speed's register value of a signed speed in speed units (CCW positive)."""
        if self.sign_magnitude:
            return encode_signed_magnitude(abs(units), units < 0)
        return round(units)

    def decode_speed(self, raw: int) -> int:
        """Signed speed units (CCW positive) of a Present Speed / Velocity value."""
        return decode_signed_magnitude(raw) if self.sign_magnitude else raw

    def encode_load(self, fraction: float) -> int:
        """Present Load / Current of a signed load, ``fraction`` of the stall torque (CCW +)."""
        units = fraction * self.load_units_at_stall
        if self.sign_magnitude:
            return encode_signed_magnitude(abs(units), units < 0)
        return max(-0x8000, min(0x7FFF, round(units)))

    def load_percent(self, raw: int) -> float:
        """Signed percent of the stall torque (CCW positive) of a Present Load / Current value."""
        value = decode_signed_magnitude(raw) if self.sign_magnitude else raw
        return value * 100.0 / self.load_units_at_stall

    def drive_gains(self, p: int, i: int, d: int) -> tuple[int, int, int]:
        """The P, I, D register values in the 1.0 firmware's units (the motor model's)."""
        if self.protocol != 2.0:
            return p, i, d
        return round(p * _P_TO_1), round(i * _I_TO_1), round(d * _D_TO_1)


def _range_max(table: ControlTable, name: str) -> int:
    valid = table[name].valid_range
    if valid is None:
        raise ValueError(f"{table.model}: {name} has no range")
    return valid[1]


@cache
def _roles(table: ControlTable) -> RegisterRoles:
    if table.protocol == 1.0:
        return RegisterRoles(
            protocol=1.0,
            speed_cap="moving_speed",
            torque_cap="torque_limit",
            torque_cap_at_power_on="max_torque",
            torque_full_scale=_range_max(table, "max_torque"),
            goal_low="cw_angle_limit",
            goal_high="ccw_angle_limit",
            present_speed="present_speed",
            present_load="present_load",
            load_units_at_stall=LOAD_UNITS_AT_STALL,
            present_voltage="present_voltage",
            current_limit=None,
            registered="registered",
            gains=("p_gain", "i_gain", "d_gain"),
            sign_magnitude=True,
        )
    if table.protocol == 2.0:
        current = "present_current" in table
        return RegisterRoles(
            protocol=2.0,
            speed_cap="profile_velocity",
            torque_cap="goal_pwm",
            torque_cap_at_power_on="pwm_limit",
            torque_full_scale=_range_max(table, "pwm_limit"),
            goal_low="min_position_limit",
            goal_high="max_position_limit",
            present_speed="present_velocity",
            present_load="present_current" if current else "present_load",
            load_units_at_stall=_range_max(table, "current_limit")
            if current
            else LOAD_UNITS_AT_STALL,
            present_voltage="present_input_voltage",
            current_limit="current_limit" if current else None,
            registered="registered_instruction",
            gains=("position_p_gain", "position_i_gain", "position_d_gain"),
            sign_magnitude=False,
        )
    raise ValueError(f"{table.model}: no register roles for Protocol {table.protocol}")


def roles_for(table: ControlTable) -> RegisterRoles:
    """The :class:`RegisterRoles` of ``table``'s layout (raises ``ValueError`` for a protocol
    without one)."""
    return _roles(table)
