"""Servo drivers (MX on Protocol 1.0; MX(2.0) and X series on 2.0): registers by name, SI units,
error bits as exceptions.

One driver class serves both memory layouts: what differs (Moving Speed or Profile Velocity,
Present Load or Present Current, sign-magnitude or two's complement) comes from the table's
:class:`~hal.register_roles.RegisterRoles`. A driver is bound to its model's control table
(``firmware_config/control_tables``), so a new model is a new table and nothing here; a subclass
exists only where a model adds behaviour (:class:`MX64`'s current sensor), registered in
:data:`_BEHAVIOUR`. :func:`servo_driver` picks the class.

Units, on the servo's **output shaft** (the conversions live in :mod:`hal.units` and
:mod:`hal.register_roles`):

- Angle: ``radians = ticks * 2*pi / ticks_per_revolution`` (the control table's; 4096 on the MX).
  Tick 0 is shaft angle 0, and the angle grows counter-clockwise with the tick count. Joint angles
  (URDF zero, direction, mounting offset) are the calibration layer's business, not the driver's.
- Speed: the table's ``speed_unit_rpm`` (0.114 rpm on 1.0, 0.229 on 2.0) per register unit;
  rad/s outside, counter-clockwise positive (1.0's sign-magnitude values decoded).
- Load: percent of the stall torque, signed like the speed (1.0 and load-reporting 2.0 models:
  0.1 % per unit; current-reporting models: see :mod:`hal.register_roles`).
- Voltage 0.1 V per unit (volts outside), temperature in °C, MX-64 (1.0) Current
  ``4.5 mA * (value - 2048)`` (amperes outside).

A driver does one thing per call and raises the bus's typed errors (:mod:`hal.errors`).
"""

from __future__ import annotations

from dataclasses import dataclass

from hal.bus import Bus
from hal.control_table import (
    ControlTable,
    control_table,
    control_table_for_model_number,
    known_models,
)
from hal.errors import (
    BusTimeoutError,
    InputVoltageError,
    OverheatingError,
    OverloadError,
    WrongModelError,
    describe_error_bits,
)
from hal.register_roles import POSITION_MODE, RegisterRoles, roles_for
from hal.registers import decode_registers
from hal.units import (
    MOVING_SPEED_MAX,
    amperes_from_register,
    rad_s_to_register,
    radians_to_ticks,
    register_to_rad_s,
    ticks_to_radians,
    volts_from_register,
)

__all__ = [
    "MX64",
    "DynamixelServo",
    "ServoStatus",
    "known_drivers",
    "servo_driver",
]


@dataclass(frozen=True)
class ServoStatus:
    """A snapshot of one servo.

    ``position_ticks`` (0..4095) and ``position_rad`` (shaft radians), ``speed_rad_s`` and
    ``load_percent`` signed counter-clockwise positive, ``voltage_v`` in volts, ``temperature_c``
    in °C, ``torque_limit`` the torque cap in register units (Torque Limit or Goal PWM; 0 on 1.0:
    the Shutdown mask cut the torque). ``error_bits`` is the error byte of the status packets
    that carried these values, ``error_names`` what it means.
    """

    servo_id: int
    model: str
    position_ticks: int
    position_rad: float
    speed_rad_s: float
    load_percent: float
    voltage_v: float
    temperature_c: float
    torque_enabled: bool
    torque_limit: int
    error_bits: int
    error_names: tuple[str, ...] = ()

    @property
    def errors(self) -> list[str]:
        """What the error byte means, e.g. ``["overload error"]``."""
        return list(self.error_names)


class DynamixelServo:
    """A Dynamixel servo of ``model`` ("MX-64", "XM430-W350", ...) on a :class:`~hal.bus.Bus`,
    bound to that model's control table (a :class:`KeyError` naming the known models if there
    is none).

    Call :meth:`connect` before anything else to check that the servo at ``servo_id`` is the
    expected model. ``close`` turns its torque off.
    """

    def __init__(self, bus: Bus, servo_id: int, model: str) -> None:
        self.bus = bus
        self.servo_id = servo_id
        self.model = model
        self.table: ControlTable = control_table(model)
        self.roles: RegisterRoles = roles_for(self.table)

    def __repr__(self) -> str:
        return (
            f"{type(self).__name__}({self.model!r}, servo_id={self.servo_id}, "
            f"port={self.bus.port_name!r})"
        )

    # -- connection --------------------------------------------------------------------------

    def connect(self) -> None:
        """Ping the servo, check its Model Number, and read its Status Return Level (at 1 the
        bus then sends writes without waiting for a status packet).

        Raises :class:`~hal.errors.BusTimeoutError` when nothing answers,
        :class:`~hal.errors.StatusReturnLevelError` when the servo answers PING only (Status
        Return Level 0: nothing can be read) and :class:`~hal.errors.WrongModelError` when
        another model answers.
        """
        found = self.bus.ping(self.servo_id)
        if found is None:
            raise BusTimeoutError(
                f"servo {self.servo_id} ({self.model}) does not answer PING at {self.bus.baudrate} "
                f"bps on {self.bus.port_name}: check the servo's ID, its baud rate and its power "
                "and cable"
            )
        if found != self.table.model_number:
            other = control_table_for_model_number(found, self.table.protocol)
            name = other.model if other else "an unknown model"
            raise WrongModelError(
                f"servo {self.servo_id} is {name} (model number {found}), expected {self.model} "
                f"(model number {self.table.model_number}) at this ID"
            )
        self.bus.expect_status_return_level(self.servo_id, self.read("status_return_level"))

    def operating_mode(self) -> int:
        """Operating Mode (Protocol 2.0; 3 = position); a 1.0 servo in joint mode counts as 3."""
        if not self.roles.has_operating_mode:
            return POSITION_MODE
        return self.read("operating_mode")

    def reboot(self) -> None:
        """REBOOT (Protocol 2.0): RAM to power-on values, a latched hardware error cleared."""
        self.bus.reboot(self.servo_id)

    def recover_from_shutdown(self, *, overload: bool) -> bool:
        """Clear a Protocol 2.0 shutdown the way a 1.0 servo recovers; whether it rebooted.

        A 1.0 servo needs nothing here (its conditions clear by themselves, and the Torque
        Limit write that re-enables it also clears an overload). A 2.0 servo latches the cause
        in Hardware Error Status until a REBOOT: this reboots it when the latched causes are
        over-temperature or input voltage that now read within their limits, and with
        ``overload`` also an overload (the caller's explicit choice, as writing a non-zero Torque
        Limit is on 1.0). RAM returns to power-on values (torque off); re-apply the settings
        after it.
        """
        if not self.roles.has_operating_mode:
            return False
        latched = self._read_unraised("hardware_error_status")
        clearable = InputVoltageError.bit | OverheatingError.bit
        if overload:
            clearable |= OverloadError.bit
        if not latched or latched & ~clearable:
            return False
        read = self._read_unraised
        hot = latched & OverheatingError.bit
        if hot and read("present_temperature") > read("temperature_limit"):
            return False
        if latched & InputVoltageError.bit:
            volts = read(self.roles.present_voltage)
            if not read("min_voltage_limit") <= volts <= read("max_voltage_limit"):
                return False
        self.reboot()
        return True

    def _read_unraised(self, name: str) -> int:
        """Register ``name``, read even while the servo reports an error (raises only when the
        reply carries no data)."""
        register = self.table[name]
        reply = self.bus.read_status(self.servo_id, register.address, register.size)
        if len(reply.data) != register.size:
            raise self.bus.servo_error(self.servo_id, reply.error, f"READ of {name}")
        return decode_registers(self.table, register.address, reply.data, [name])[name]

    def close(self) -> None:
        """Turn the torque off (the shaft goes limp). The bus stays open."""
        self.torque_off()

    # -- registers ---------------------------------------------------------------------------

    def read(self, name: str) -> int:
        """Register ``name`` in register units."""
        return self.bus.read(self.servo_id, self.table, name)

    def write(self, name: str, value: int) -> None:
        """Write register ``name`` (register units); refused before sending if out of range."""
        self.bus.write(self.servo_id, self.table, name, value)

    def torque_on(self) -> None:
        self.write("torque_enable", 1)

    def torque_off(self) -> None:
        self.write("torque_enable", 0)

    # -- units -------------------------------------------------------------------------------

    @property
    def speed_unit_rpm(self) -> float:
        """Rpm per speed register unit (the control table's)."""
        return self.table.physical.speed_unit_rpm

    @property
    def ticks_per_revolution(self) -> int:
        """Position ticks per shaft revolution (the control table's)."""
        return self.table.physical.ticks_per_revolution

    def position_ticks(self) -> int:
        """Present Position in ticks."""
        return self.read("present_position")

    def position(self) -> float:
        """Present Position in shaft radians."""
        return ticks_to_radians(self.position_ticks(), self.ticks_per_revolution)

    def set_goal_ticks(self, ticks: int) -> None:
        """Goal Position in ticks (0..4095 on the MX)."""
        self.write("goal_position", ticks)

    def set_goal(self, radians: float) -> None:
        """Goal Position in shaft radians (0..2*pi; the nearest tick is sent)."""
        self.set_goal_ticks(radians_to_ticks(radians, self.ticks_per_revolution))

    def speed(self) -> float:
        """Present Speed (Velocity) in rad/s, counter-clockwise positive."""
        raw = self.read(self.roles.present_speed)
        return register_to_rad_s(self.roles.decode_speed(raw), self.speed_unit_rpm)

    def set_moving_speed(self, rad_s: float | None) -> None:
        """The speed cap (Moving Speed, Profile Velocity) in rad/s; None: no cap (register 0).

        A positive speed below half a register unit is sent as 1 unit, not as 0 (which would mean
        full speed). Raises ``ValueError`` for a negative speed or one above the register's top
        (1023 units of Moving Speed in joint mode, Profile Velocity's range).
        """
        name = self.roles.speed_cap
        if rad_s is None:
            self.write(name, 0)
            return
        if rad_s <= 0:
            raise ValueError(f"moving speed must be positive (or None for full speed), got {rad_s}")
        units = max(1, rad_s_to_register(rad_s, self.speed_unit_rpm))
        valid = self.table[name].valid_range
        most = MOVING_SPEED_MAX if self.roles.sign_magnitude or valid is None else valid[1]
        if units > most:
            top = register_to_rad_s(most, self.speed_unit_rpm)
            raise ValueError(f"moving speed {rad_s:.3f} rad/s is above the maximum {top:.3f} rad/s")
        self.write(name, units)

    def load_percent(self) -> float:
        """Present Load in percent of the stall torque, counter-clockwise positive."""
        return self.roles.load_percent(self.read(self.roles.present_load))

    def voltage(self) -> float:
        """Present (Input) Voltage in volts."""
        return volts_from_register(self.read(self.roles.present_voltage))

    def temperature(self) -> float:
        """Present Temperature in °C."""
        return float(self.read("present_temperature"))

    def status(self) -> ServoStatus:
        """Position, speed, load, voltage, temperature, torque state and error bits.

        Two READs: Torque Enable, then the block from the torque cap to Present Temperature.
        Error bits do not raise here: :attr:`ServoStatus.error_bits` is the OR of both replies'
        error bytes. A reply with error bits but no data raises the servo's error.
        """
        roles = self.roles
        enable = self._read_status_block(("torque_enable",))
        block = self._read_status_block(
            (
                roles.torque_cap,
                "present_position",
                roles.present_speed,
                roles.present_load,
                roles.present_voltage,
                "present_temperature",
            )
        )
        values = {**enable[0], **block[0]}
        error = enable[1] | block[1]
        return ServoStatus(
            servo_id=self.servo_id,
            model=self.model,
            position_ticks=values["present_position"],
            position_rad=ticks_to_radians(values["present_position"], self.ticks_per_revolution),
            speed_rad_s=register_to_rad_s(
                roles.decode_speed(values[roles.present_speed]), self.speed_unit_rpm
            ),
            load_percent=roles.load_percent(values[roles.present_load]),
            voltage_v=volts_from_register(values[roles.present_voltage]),
            temperature_c=float(values["present_temperature"]),
            torque_enabled=bool(values["torque_enable"]),
            torque_limit=values[roles.torque_cap],
            error_bits=error,
            error_names=tuple(self._error_names(error)),
        )

    def _error_names(self, error: int) -> list[str]:
        if not error:
            return []
        if self.roles.protocol == 1.0:
            return describe_error_bits(error)
        return self.bus.servo_error(self.servo_id, error, "status").names

    def _read_status_block(self, names: tuple[str, ...]) -> tuple[dict[str, int], int]:
        """The registers ``names`` (one block) and the reply's error byte."""
        start = min(self.table[n].address for n in names)
        length = max(self.table[n].end for n in names) - start
        reply = self.bus.read_status(self.servo_id, start, length)
        if len(reply.data) != length:  # error bits and no data: raise them
            raise self.bus.servo_error(self.servo_id, reply.error, "status READ")
        return decode_registers(self.table, start, reply.data, names), reply.error


class MX64(DynamixelServo):
    """Dynamixel MX-64 on Protocol 1.0 firmware, which also reports its motor current."""

    def current(self) -> float:
        """Current in amperes: ``4.5 mA * (Current - 2048)``."""
        return amperes_from_register(self.read("current"))


_BEHAVIOUR: dict[str, type[DynamixelServo]] = {"MX-64": MX64}
"""The models whose driver adds behaviour to :class:`DynamixelServo`, by model name."""


def known_drivers() -> list[str]:
    """The models a driver can be made for: every packaged control table."""
    return known_models()


def servo_driver(bus: Bus, servo_id: int, model: str) -> DynamixelServo:
    """The driver of the ``model`` servo at ``servo_id`` on ``bus`` (not yet connected)."""
    return _BEHAVIOUR.get(model, DynamixelServo)(bus, servo_id, model)
