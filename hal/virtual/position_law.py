"""The firmware's position loop as a PWM duty: what a Dynamixel puts across its motor.

The servo's firmware (:mod:`hal.virtual.firmware`) hands its joint a
:class:`~hal.virtual.joint_model.DriveCommand`; a joint that models the motor (the simulator's DC
motor joint) keeps a :class:`PositionLoop` and calls :meth:`PositionLoop.duty` at every physics
step with the shaft's state, then puts ``duty x supply voltage`` across the motor. The law is
BAM's (Duclusaud, Passault, Padois, Ly, ICRA 2025, arXiv 2410.08650;
``bam/dynamixel/actuator.py``), measured with an oscilloscope on MX-64 and MX-106 servos and on
the XL330:

    duty = clip(error_gain * (P * e + I * 1000/2048 * 8 * integral(e dt) - D * 4/1000 * 8 * w),
                -cap, +cap)

with ``e = setpoint - angle`` in shaft radians, ``w`` the shaft's speed (rad/s), ``P``, ``I``,
``D`` the gains in Protocol 1.0 register units (``Kp = P/8``, ``Ki = I*1000/2048``,
``Kd = D*4/1000``: the I and D terms are the manual's Ki and Kd in Kp's units, which BAM did not
measure; the servos ship with I = D = 0) and ``cap = max_duty * max_torque / stall_torque``:
Torque Limit (1.0) and Goal PWM (2.0) cap the duty as a fraction of its maximum (a Current Limit
below them is folded into the same cap by the firmware's drive command).

The setpoint (the goal the firmware tracks) moves toward Goal Position at the speed cap (Moving
Speed on 1.0, Profile Velocity on 2.0) when the cap is below the motor's no-load speed, and jumps
to it otherwise (Moving Speed 0 means no speed control). Profile Acceleration is not applied. The
integral is kept while the loop drives and cleared when it stops.
"""

from __future__ import annotations

from hal.motor_model import PositionLaw
from hal.virtual.joint_model import DriveCommand

__all__ = ["PositionLoop"]

_I_SCALE = 1000 / 2048 * 8  # the I term in P's units (Ki / Kp per register unit)
_D_SCALE = 4 / 1000 * 8  # the D term in P's units (Kd / Kp per register unit)


class PositionLoop:
    """One servo's position loop: its law, and its memory between physics steps.

    ``stall_torque_nm`` turns a drive's torque cap into a duty cap; ``no_load_speed`` (rad/s) is
    the speed at or above which the speed cap does not shape the goal.
    """

    __slots__ = (
        "_cap",
        "_drive",
        "_gain_d",
        "_gain_i",
        "_gain_p",
        "_law",
        "_no_load_speed",
        "_shaped",
        "_stall_torque",
        "integral",
        "setpoint",
    )

    def __init__(self, law: PositionLaw, stall_torque_nm: float, no_load_speed: float) -> None:
        self._law = law
        self._stall_torque = stall_torque_nm
        self._no_load_speed = no_load_speed
        self._drive: DriveCommand | None = None
        self._cap = self._gain_p = self._gain_i = self._gain_d = 0.0
        self._shaped = False
        self.setpoint: float | None = None
        """The goal the loop tracks (shaft rad); None until its first step after a reset."""
        self.integral = 0.0
        """The integral of the error (rad*s)."""

    def reset(self) -> None:
        """Start again from wherever the shaft is at the next step (after a teleport)."""
        self.setpoint = None
        self.integral = 0.0

    def cap(self, drive: DriveCommand) -> float:
        """The largest duty ``drive`` allows."""
        self._bind(drive)
        return self._cap

    def _bind(self, drive: DriveCommand) -> None:
        if drive is self._drive:
            return
        law = self._law
        self._drive = drive
        driving = (
            drive.torque_enabled and drive.max_torque > 0 and bool(drive.p_gain or drive.i_gain)
        )
        self._cap = (
            law.max_duty * min(1.0, drive.max_torque / self._stall_torque) if driving else 0.0
        )
        self._gain_p = law.error_gain * drive.p_gain
        self._gain_i = law.error_gain * drive.i_gain * _I_SCALE
        self._gain_d = law.error_gain * drive.d_gain * _D_SCALE
        self._shaped = 0 < drive.max_speed < self._no_load_speed

    def duty(self, drive: DriveCommand, angle: float, velocity: float, dt: float) -> float:
        """The duty (signed fraction of the supply voltage) over the next ``dt`` seconds for a
        shaft at ``angle`` (rad) turning at ``velocity`` (rad/s). A drive that does not drive
        (torque off, no torque cap, P = I = 0) gives 0 and leaves the setpoint on the shaft."""
        if drive is not self._drive:
            self._bind(drive)
        cap = self._cap
        if not cap:
            self.setpoint = angle
            self.integral = 0.0
            return 0.0
        goal = drive.goal_angle
        if self._shaped:
            setpoint = angle if self.setpoint is None else self.setpoint
            step = drive.max_speed * dt
            setpoint = min(max(goal, setpoint - step), setpoint + step)
        else:
            setpoint = goal
        self.setpoint = setpoint
        error = setpoint - angle
        duty = self._gain_p * error
        if self._gain_i:
            self.integral += error * dt
            duty += self._gain_i * self.integral
        if self._gain_d:
            duty -= self._gain_d * velocity  # the setpoint's own motion left out
        return cap if duty > cap else -cap if duty < -cap else duty
