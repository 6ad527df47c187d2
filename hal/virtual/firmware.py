"""The firmware dynamics of a virtual servo: drive, Present values, conditions, shutdown, power.

:class:`Firmware` runs on a :class:`~hal.virtual.memory.MemoryImage` and a shaft
(:class:`~hal.virtual.joint_model.JointModel`; without one the shaft stays at tick 2048). It is
the same for every protocol and memory layout: it finds the registers it drives and reports
through :class:`~hal.register_roles.RegisterRoles` (Moving Speed or Profile Velocity, Torque Limit
or Goal PWM, ...). An instruction dispatch writes the memory and calls
:meth:`Firmware.after_write`, :meth:`Firmware.refresh_present` before it reads, and
:meth:`Firmware.apply_shutdown` with each status packet's error bits (1.0) or the conditions
(2.0). The names below are Protocol 1.0's; the roles module gives their 2.0 counterparts.

Drive. Whenever a drive register (Goal Position, the speed cap, the torque cap, Torque Enable, the
P/I/D gains) changes, the joint gets a :class:`~hal.virtual.joint_model.DriveCommand`: goal in
shaft radians, the speed cap in rad/s (0: the no-load speed), the torque cap in N*m (Torque Limit
/ 1023 or Goal PWM / 885 x stall torque, and no more than Current Limit allows on
current-reporting 2.0 models), the gains in 1.0 units. Operating Mode (2.0) is stored;
the shaft is always position-controlled, and Homing Offset, Profile Acceleration and Drive Mode
are stored but not applied.

Present values. Present Position (ticks, modulo one turn), Speed (speed units) and Load (encoded
as the layout's role says), Moving and Realtime Tick (ms of simulated time, 15 bits) are read from
the shaft whenever the memory is read; so is Present PWM (2.0: 885 = 100 % duty) when the joint
models the motor's duty.

Conditions (bits 0x01 input voltage, 0x04 overheating, 0x20 overload: the bits of Protocol 1.0's
error byte, of 2.0's Hardware Error Status and of the Shutdown register on both) are active while
Present Voltage lies outside [Min, Max Voltage Limit], Present Temperature above Temperature
Limit, and while the overload latch is set. Whenever an error byte (conditions plus instruction
bits) meets the Shutdown mask, Torque Limit is set to 0 and the joint gets a zero-torque drive;
writing a non-zero Torque Limit re-enables, but only sticks once the masked condition has
cleared. On 2.0 a shutdown turns Torque Enable off and latches the bits in Hardware Error Status
until a reboot (:attr:`Firmware.hardware_error`). Conditions are checked when a packet is
handled, by the setters, and at a clock step that changes one of them.

Dynamics (:meth:`Firmware.advance`, called by the bus at every clock step)
    Overload: the servo is stalled while the motor drives (Torque Enable 1, Torque Limit > 0),
    the shaft has not reached its goal (``ShaftState.moving``) and the applied torque is at least
    :data:`OVERLOAD_TORQUE_FRACTION` of the torque cap (Torque Limit / 1023 x stall torque). A
    stall lasting ``overload_time`` seconds (default :data:`DEFAULT_OVERLOAD_TIME_S`) sets the
    overload latch. ROBOTIS documents no figure for Protocol 1.0 MX firmware (the manual says
    only "the current load cannot be controlled with the set maximum torque"; ROBOTIS support
    describes the X series' overload as a high current for "a few seconds"), so 1 s is our
    choice. The latch holds (the Overload bit stays in every status packet) until a non-zero
    Torque Limit is written, :meth:`Firmware.set_overload` clears it, or a power cycle. It
    does not clear when the load drops: with the default Shutdown mask the torque cut itself
    drops the load at once, and a client must still see why its servo went limp. Re-enabled
    against the same obstacle, the servo trips again after another ``overload_time``.
    Heat: Present Temperature follows :class:`~hal.virtual.thermal.ThermalModel` (first order,
    load fraction = applied torque / stall torque, counted only while the motor drives);
    :meth:`Firmware.set_temperature` moves the temperature and the model goes on from there.
    The state is sampled at the end of each clock step and held over the step; the bus steps at
    every packet and every wait, so the resolution is the client's traffic.

Power: :meth:`Firmware.power_off` (an unplugged cable) leaves the servo deaf and mute, its motor
limp; it keeps cooling. :meth:`Firmware.power_cycle` powers it on again.

Power-on (construction, :meth:`Firmware.power_cycle`): RAM from the YAML initial values, Torque
Limit = Max Torque, Present values from the joint, Goal Position = Present Position, Lock = 0,
nothing registered, then the RAM overrides. :meth:`Firmware.factory_reset` restores every EEPROM
value (ID 1, baud value 34 included), forgets the RAM overrides and powers on again.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Mapping

from hal.control_table import ServoPhysics
from hal.errors import InputVoltageError, OverheatingError, OverloadError
from hal.register_roles import roles_for
from hal.units import (
    radians_to_ticks,
    register_from_volts,
    rpm_to_rad_s,
    ticks_to_radians,
)
from hal.virtual.joint_model import DriveCommand, JointModel
from hal.virtual.memory import MemoryImage
from hal.virtual.thermal import ThermalModel

__all__ = ["DEFAULT_OVERLOAD_TIME_S", "OVERLOAD_TORQUE_FRACTION", "Firmware"]

_log = logging.getLogger(__name__)

OVERLOAD_TORQUE_FRACTION = 0.95
"""Fraction of the torque cap (Torque Limit x stall torque) at which a blocked shaft stalls."""

DEFAULT_OVERLOAD_TIME_S = 1.0
"""Seconds (simulated) a stall must last before the Overload bit is raised."""

_STATIC_POSITION = 2048  # shaft position (ticks) of a servo without a joint model
_DEFAULT_SUPPLY_V = 12.0  # the supply voltage at power-on
_PWM_FULL_SCALE = 885  # Present PWM at 100 % duty (0.113 % units, Protocol 2.0)


class Firmware:
    """The dynamics of one servo on ``image`` (see the module docstring).

    ``thermal`` is the motor's heat model (its ambient is also the power-on temperature),
    ``overload_time`` the seconds a stall lasts before Overload, ``ram_overrides`` RAM register
    values applied at every power-on. ``physics`` is the motor behind the registers (default: the
    model's own): its stall torque scales Torque Limit and Present Load, its no-load speed caps
    Moving Speed. Construction powers the servo on.
    """

    def __init__(
        self,
        image: MemoryImage,
        joint: JointModel | None = None,
        *,
        thermal: ThermalModel | None = None,
        overload_time: float = DEFAULT_OVERLOAD_TIME_S,
        ram_overrides: Mapping[str, int] | None = None,
        physics: ServoPhysics | None = None,
    ) -> None:
        if overload_time < 0:
            raise ValueError(f"overload_time must be >= 0 s, got {overload_time}")
        table = image.table
        physics = physics or table.physical
        self.image = image
        self.roles = roles = roles_for(table)
        """Which register plays which role in this layout (:mod:`hal.register_roles`)."""
        self.thermal = thermal or ThermalModel()
        self.overload_time = overload_time
        self.ram_overrides: dict[str, int] = dict(ram_overrides or {})
        """RAM register values applied at every power-on (a factory reset forgets them)."""
        self.now = 0.0
        """Simulated time (s) of the packet being handled: Realtime Tick counts it."""
        self._joint = joint
        self._sent_key = b""  # the drive registers' bytes of the command last sent
        self._sent_command: DriveCommand | None = None
        self._physics = physics
        self._stall_torque = physics.stall_torque_nm
        self._ticks = physics.ticks_per_revolution
        self._rad_s_per_speed_unit = rpm_to_rad_s(physics.speed_unit_rpm)
        # the hot path (every clock step, every packet) reads and writes these registers by
        # address: (address, size, signed)
        self._memory = image.data
        self._torque_cap_at = self._slot(roles.torque_cap)
        self._current_limit_at = (
            None if roles.current_limit is None else self._slot(roles.current_limit)
        )
        self._torque_enable_at = image.unsigned_at("torque_enable", 1)
        self._id_at = image.unsigned_at("id", 1)
        limits = [table[name] for name in ("min_voltage_limit", "max_voltage_limit")]
        limits.append(table["temperature_limit"])
        for register in limits:
            if register.size > 2 or register.signed:
                raise ValueError(f"{table.model}: {register.name} is not 1 or 2 unsigned bytes")
        if table[roles.torque_cap].size != 2:
            raise ValueError(f"{table.model}: {roles.torque_cap} is not 2 bytes")
        # (address, whether 2 bytes) of the voltage limits and the temperature limit
        self._limits_at = tuple((r.address, r.size == 2) for r in limits)
        self._present_at = (
            self._slot("realtime_tick"),
            self._slot("present_position"),
            self._slot(roles.present_speed),
            self._slot(roles.present_load),
            image.unsigned_at("moving", 1),
        )
        drive_names = {"goal_position", "torque_enable", roles.speed_cap, roles.torque_cap}
        if roles.current_limit is not None:
            drive_names.add(roles.current_limit)
        self._drive_registers = frozenset({*drive_names, *roles.gains})
        self._present_pwm_at = self._slot("present_pwm") if "present_pwm" in table else None
        self._present_unsigned_words = all(
            size == 2 and not signed for _, size, signed in self._present_at[1:4]
        )
        # the bytes holding the drive registers: unchanged bytes, unchanged drive command
        drive = [table[name] for name in self._drive_registers]
        self._drive_span = (min(r.address for r in drive), max(r.end for r in drive))
        goal = table["goal_position"]
        self._goal_in_span = (goal.address - self._drive_span[0], goal.end - self._drive_span[0])
        self._hardware_error = 0  # Protocol 2.0: condition bits latched by a shutdown
        self._voltage = register_from_volts(_DEFAULT_SUPPLY_V)  # 0.1 V units
        self._temperature = self.thermal.ambient_c  # degC, unrounded
        self._overload = False
        self._stall_time = 0.0  # s the shaft has been stalled so far
        self.powered = True
        """Whether the servo has power (False after :meth:`power_off`; read-only outside)."""
        self.power_cycle()

    def _slot(self, name: str) -> tuple[int, int, bool]:
        register = self.image.table[name]
        return register.address, register.size, register.signed

    def _value(self, slot: tuple[int, int, bool]) -> int:
        address, size, signed = slot
        return int.from_bytes(self._memory[address : address + size], "little", signed=signed)

    def _store(self, slot: tuple[int, int, bool], value: int) -> None:
        address, size, signed = slot
        self._memory[address : address + size] = value.to_bytes(size, "little", signed=signed)

    # -- state -------------------------------------------------------------------------------

    @property
    def hardware_error(self) -> int:
        """Protocol 2.0's Hardware Error Status: the condition bits (same bits as 1.0's error
        byte: 0x01 input voltage, 0x04 overheating, 0x20 overload) that met the Shutdown mask,
        latched until a reboot or power cycle. Always 0 on Protocol 1.0."""
        return self._hardware_error

    @property
    def driving(self) -> bool:
        """Whether the motor drives: powered, Torque Enable 1 and a non-zero torque cap."""
        memory = self._memory
        return (
            self.powered
            and memory[self._torque_enable_at] == 1
            and self._value(self._torque_cap_at) != 0
        )

    @property
    def voltage_register(self) -> int:
        """The supply voltage as Present Voltage reports it (0.1 V units)."""
        return self._voltage

    @property
    def temperature(self) -> float:
        """The motor's temperature (degC, unrounded; Present Temperature is it rounded)."""
        return self._temperature

    def set_supply_voltage(self, volts: float) -> None:
        """Set the supply voltage (V); outside the voltage limits raises the Input Voltage bit."""
        self._voltage = max(0, min(255, register_from_volts(volts)))
        self.image.set(self.roles.present_voltage, self._voltage)
        self.apply_shutdown(self.condition_bits())

    def set_temperature(self, celsius: float) -> None:
        """Set the internal temperature (degC); above Temperature Limit: Overheating bit.

        The thermal model goes on from this temperature (a hot servo cools toward ambient).
        """
        self._temperature = float(celsius)
        self.image.set("present_temperature", self._temperature_register())
        self.apply_shutdown(self.condition_bits())

    def set_overload(self, overloaded: bool) -> None:
        """Set or clear the overload latch (Overload bit), as if the firmware had detected it."""
        self._overload = overloaded
        self._stall_time = 0.0
        self.apply_shutdown(self.condition_bits())

    def condition_bits(self) -> int:
        """Error bits of the conditions active now (input voltage, overheating, overload)."""
        bits = 0
        memory = self._memory
        (low_at, low_wide), (high_at, high_wide), (hot_at, hot_wide) = self._limits_at
        low = memory[low_at] | (memory[low_at + 1] << 8 if low_wide else 0)
        high = memory[high_at] | (memory[high_at + 1] << 8 if high_wide else 0)
        hot = memory[hot_at] | (memory[hot_at + 1] << 8 if hot_wide else 0)
        if not low <= self._voltage <= high:
            bits |= InputVoltageError.bit
        if self._temperature_register() > hot:
            bits |= OverheatingError.bit
        if self._overload:
            bits |= OverloadError.bit
        return bits

    # -- simulated time ----------------------------------------------------------------------

    def advance(self, seconds: float) -> None:
        """Let ``seconds`` of simulated time pass: overload detection and heating.

        The bus calls this at every clock step, after its World has moved; the shaft state at the
        end of the step stands for the whole step. The Shutdown mask is applied when a condition
        changes here (the others change when a packet is handled and in the setters, which apply
        it).
        """
        if seconds <= 0:
            return
        memory = self._memory
        address, _, signed = self._torque_cap_at  # 2 bytes on every layout
        torque_cap = memory[address] | memory[address + 1] << 8
        if signed and torque_cap & 0x8000:
            torque_cap -= 0x10000
        driving = self.powered and torque_cap != 0 and memory[self._torque_enable_at] == 1
        state = self._joint.state() if driving and self._joint is not None else None
        stall_torque = self._stall_torque
        load = abs(state.torque) / stall_torque if state is not None else 0.0
        temperature = self._temperature
        before = round(temperature)
        thermal = self.thermal
        if type(thermal) is ThermalModel:  # ThermalModel.step, inlined (the bus's hot path)
            target = thermal.ambient_c + thermal.rise_at_stall_c * load**2
            if temperature != target:
                temperature = target + (temperature - target) * math.exp(
                    -seconds / thermal.time_constant_s
                )
        else:
            temperature = thermal.step(temperature, load, seconds)
        self._temperature = temperature
        after = round(temperature)
        changed = after != before
        if changed:  # clamp to the register's range only when it matters
            before = max(0, min(255, before))
            after = max(0, min(255, after))
            changed = after != before
        if changed:
            self.image.set("present_temperature", after)
        # stalled: short of its goal, the shaft gets (nearly) all the torque the cap allows
        if (
            state is not None
            and state.moving
            and abs(state.torque)
            >= OVERLOAD_TORQUE_FRACTION
            * self.roles.torque_cap_nm(torque_cap, stall_torque, self._current_limit())
        ):
            self._stall_time += seconds
            if not self._overload and self._stall_time >= self.overload_time:
                _log.info(
                    "servo %d overloaded: stalled for %.3f s",
                    memory[self._id_at],
                    self._stall_time,
                )
                self._overload = changed = True
        else:
            self._stall_time = 0.0
        if changed and self.powered:
            self.apply_shutdown(self.condition_bits())

    # -- power -------------------------------------------------------------------------------

    def power_off(self) -> None:
        """Cut the power (an unplugged cable): the servo neither executes nor answers anything,
        its motor goes limp, and RAM is lost until :meth:`power_cycle` powers it on again."""
        self.powered = False
        self.image.set("torque_enable", 0)
        self.send_drive()

    def power_cycle(self) -> None:
        """Switch the servo off and on: RAM back to power-on values, EEPROM kept."""
        image = self.image
        self.powered = True
        self._overload = False
        self._stall_time = 0.0
        self._hardware_error = 0
        roles = self.roles
        image.load_ram_defaults()
        image.set(roles.torque_cap, image.get(roles.torque_cap_at_power_on))
        image.set(roles.present_voltage, self._voltage)
        image.set("present_temperature", self._temperature_register())
        image.set("present_position", _STATIC_POSITION)
        self.refresh_present()
        image.set("goal_position", image.get("present_position"))
        for name, value in self.ram_overrides.items():
            image.set(name, value)
        self.apply_shutdown(self.condition_bits())
        self.send_drive()

    def factory_reset(self) -> None:
        """Restore every EEPROM value (ID 1 and the factory baud rate included), then power
        on."""
        self.image.load_eeprom_defaults()
        self.ram_overrides = {}
        self.power_cycle()

    # -- memory and shaft --------------------------------------------------------------------

    def after_write(self, names: frozenset[str]) -> None:
        """React to a client's write of the registers ``names``: on Protocol 1.0 a non-zero
        Torque Limit clears the overload latch (and re-arms it); a drive register sends a new
        drive command."""
        roles = self.roles
        torque_cap_written = roles.torque_cap in names and self.image.get(roles.torque_cap)
        if torque_cap_written and not roles.eeprom_locked_by_torque:
            self._overload = False
            self._stall_time = 0.0
        if not names.isdisjoint(self._drive_registers):
            self.send_drive()

    def apply_shutdown(self, error: int) -> None:
        """Cut the torque if the error bits ``error`` meet the Shutdown mask.

        Protocol 1.0: Torque Limit goes to 0 (a non-zero write re-enables). Protocol 2.0: Torque
        Enable goes to 0 and the bits are latched in Hardware Error Status until a reboot.
        """
        image = self.image
        matched = error & image.get("shutdown")
        if not matched:
            return
        if self.roles.eeprom_locked_by_torque:
            if matched & ~self._hardware_error:
                self._hardware_error |= matched
                image.set("hardware_error_status", self._hardware_error)
            if image.get("torque_enable"):
                _log.info("servo %d shut down (hardware error 0x%02X)", self._servo_id(), matched)
                image.set("torque_enable", 0)
                self.send_drive()
        elif image.get(self.roles.torque_cap) != 0:
            _log.info("servo %d shut down (error byte 0x%02X)", self._servo_id(), error)
            image.set(self.roles.torque_cap, 0)
            self.send_drive()

    def _current_limit(self) -> int | None:
        """Current Limit, where the layout has one that caps the torque."""
        slot = self._current_limit_at
        return None if slot is None else self._value(slot)

    def _servo_id(self) -> int:
        return self._memory[self._id_at]

    def send_drive(self) -> None:
        """Command the joint from the drive registers (unless it runs that command already)."""
        if self._joint is None:
            return
        start, end = self._drive_span
        key = bytes(self._memory[start:end])  # every drive register (and bytes between them)
        sent_key, command = self._sent_key, self._sent_command
        if command is not None and not self._joint_runs(command):
            command = None  # the joint runs another command now: send a whole one
        if command is not None and sent_key == key:
            return  # the joint runs this very command already (a SYNC_WRITE of unchanged goals)
        goal = ticks_to_radians(self.image.get("goal_position"), self._ticks)
        goal_start, goal_end = self._goal_in_span
        if (
            command is not None
            and key[:goal_start] == sent_key[:goal_start]
            and key[goal_end:] == sent_key[goal_end:]
        ):
            new_command = command._replace(goal_angle=goal)  # only the goal changed (a move)
        else:
            get, roles = self.image.get, self.roles
            p_name, i_name, d_name = roles.gains
            p_gain, i_gain, d_gain = roles.drive_gains(get(p_name), get(i_name), get(d_name))
            new_command = DriveCommand(
                torque_enabled=get("torque_enable") == 1,
                goal_angle=goal,
                max_speed=roles.speed_cap_rad_s(get(roles.speed_cap), self._physics),
                max_torque=roles.torque_cap_nm(
                    get(roles.torque_cap), self._stall_torque, self._current_limit()
                ),
                p_gain=p_gain,
                i_gain=i_gain,
                d_gain=d_gain,
            )
        self._joint.command(new_command)
        self._sent_key, self._sent_command = key, getattr(self._joint, "drive", None)

    def _joint_runs(self, command: DriveCommand) -> bool:
        """Whether the joint runs ``command`` (a JointModel that does not show its drive never
        does: it is sent every command)."""
        return getattr(self._joint, "drive", None) is command

    def refresh_present(self) -> None:
        """Realtime Tick from :attr:`now`; Present Position, Speed, Load and Moving from the
        shaft."""
        memory = self._memory
        tick_at, position_at, speed_at, load_at, moving_at = self._present_at
        tick = int(self.now * 1000) & 0x7FFF
        memory[tick_at[0]] = tick & 0xFF
        memory[tick_at[0] + 1] = tick >> 8
        if self._joint is None:
            return
        state = self._joint.state()
        roles = self.roles
        position = radians_to_ticks(state.angle, self._ticks) % self._ticks
        speed = roles.encode_speed(state.velocity / self._rad_s_per_speed_unit)
        load = roles.encode_load(state.torque / self._stall_torque)
        if self._present_unsigned_words:  # 1.0: all three 2-byte unsigned, in range
            for (address, _, _), value in (
                (position_at, position),
                (speed_at, speed),
                (load_at, load),
            ):
                memory[address] = value & 0xFF
                memory[address + 1] = value >> 8
        else:
            self._store(position_at, position)
            self._store(speed_at, speed)
            self._store(load_at, load)
        memory[moving_at] = 1 if state.moving else 0
        if state.duty is not None and self._present_pwm_at is not None:
            self._store(self._present_pwm_at, round(state.duty * _PWM_FULL_SCALE))

    def _temperature_register(self) -> int:
        """Present Temperature (degC, 0..255) of the modelled temperature."""
        return max(0, min(255, round(self._temperature)))
