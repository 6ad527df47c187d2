"""The firmware's position loop as a PWM duty: what a Dynamixel puts across its motor.

The servo's firmware (:mod:`hal.virtual.firmware`) hands its joint a
:class:`~hal.virtual.joint_model.DriveCommand`; a joint that models the motor
(the simulator's DC motor joint) calls :func:`position_duty` at every physics step with the shaft's
state and puts ``duty x supply voltage`` across the motor. The law is BAM's (Duclusaud,
Passault, Padois, Ly, ICRA 2025, arXiv 2410.08650; ``bam/dynamixel/actuator.py``), measured with
an oscilloscope on MX-64 and MX-106 servos and on the XL330:

    duty = clip(error_gain * (P * e + I * 1000/2048 * 8 * integral(e dt) + D * 4/1000 * 8 * de/dt),
                -cap, +cap)

with ``e = setpoint - angle`` in shaft radians, ``P``, ``I``, ``D`` the gains in Protocol 1.0
register units (``Kp = P/8``, ``Ki = I*1000/2048``, ``Kd = D*4/1000``: the I and D terms are the
manual's Ki and Kd in Kp's units, which BAM did not measure; the servos ship with I = D = 0) and
``cap = max_duty * max_torque / stall_torque``: Torque Limit (1.0) and Goal PWM (2.0) cap the duty
as a fraction of its maximum (a Current Limit below them is folded into the same cap by the
firmware's :class:`~hal.virtual.joint_model.DriveCommand`).

The setpoint (the goal the firmware tracks) moves toward Goal Position at the speed cap (Moving
Speed on 1.0, Profile Velocity on 2.0) when the cap is below the motor's no-load speed, and jumps
to it otherwise (Moving Speed 0 means no speed control). Profile Acceleration is not applied. The
integral is kept while the loop drives and cleared when it stops.
"""

from __future__ import annotations

from typing import NamedTuple

from hal.motor_model import PositionLaw
from hal.virtual.joint_model import DriveCommand

__all__ = ["LoopState", "position_duty"]

_I_SCALE = 1000 / 2048 * 8  # the I term in P's units (Ki / Kp per register unit)
_D_SCALE = 4 / 1000 * 8  # the D term in P's units (Kd / Kp per register unit)


class LoopState(NamedTuple):
    """The loop's memory between physics steps: ``setpoint`` (shaft rad, None before the first
    step) and ``integral`` of the error (rad*s)."""

    setpoint: float | None = None
    integral: float = 0.0


def position_duty(
    law: PositionLaw,
    drive: DriveCommand,
    stall_torque_nm: float,
    no_load_speed: float,
    state: LoopState,
    angle: float,
    velocity: float,
    dt: float,
) -> tuple[float, LoopState]:
    """The duty (signed fraction of the supply voltage) over the next ``dt`` seconds and the
    loop's next state, for a shaft at ``angle`` (rad) turning at ``velocity`` (rad/s).

    ``stall_torque_nm`` turns the drive's torque cap into a duty cap; ``no_load_speed`` (rad/s)
    is the speed at or above which the speed cap does not shape the goal. A drive that does not
    drive (torque off, no torque cap, P = 0 with I = 0) gives duty 0 and a cleared state.
    """
    goal = drive.goal_angle
    if not drive.torque_enabled or drive.max_torque <= 0 or not (drive.p_gain or drive.i_gain):
        return 0.0, LoopState(setpoint=angle)
    setpoint = angle if state.setpoint is None else state.setpoint
    if 0 < drive.max_speed < no_load_speed:
        step = drive.max_speed * dt
        setpoint = min(max(goal, setpoint - step), setpoint + step)
    else:
        setpoint = goal
    error = setpoint - angle
    integral = state.integral + error * dt if drive.i_gain else 0.0
    command = drive.p_gain * error + drive.i_gain * _I_SCALE * integral
    if drive.d_gain:
        command -= drive.d_gain * _D_SCALE * velocity  # the setpoint's own motion left out
    cap = law.max_duty * min(1.0, drive.max_torque / stall_torque_nm)
    duty = law.error_gain * command
    return max(-cap, min(cap, duty)), LoopState(setpoint, integral)
