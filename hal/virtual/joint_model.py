"""The seam between a virtual servo's firmware and whatever moves its output shaft.

A virtual servo owns its control table; a :class:`JointModel` owns the physics of its shaft. The
servo hands the model a :class:`DriveCommand` whenever the registers that drive the motor change,
and reads a :class:`ShaftState` back whenever it answers a READ of Present Position, Speed or
Load. A :class:`World` advances all joints of one bus together in simulated time.

Units at the seam are SI on the servo's **output shaft**: the shaft angle is
``ticks * 2*pi / ticks_per_revolution`` radians (4096 ticks on the MX; tick 0 = shaft angle 0,
counter-clockwise positive, as the register counts), speeds in rad/s, torques in N*m. Register
units (ticks, 0.114 rpm, 0.1 %; conversions in :mod:`hal.units`) stay inside the servo; URDF
joint angles, directions and mounting offsets stay inside the world.
"""

from __future__ import annotations

from typing import NamedTuple, Protocol

__all__ = ["DriveCommand", "JointModel", "ShaftState", "World"]


class DriveCommand(NamedTuple):
    """What the firmware asks of the motor.

    ``goal_angle`` in shaft radians; ``max_speed`` in rad/s (Moving Speed, with 0 already replaced
    by the model's no-load speed); ``max_torque`` in N*m (Torque Limit x stall torque; 0 when the
    Shutdown mask has cut the torque). ``p_gain``, ``i_gain``, ``d_gain`` are the raw register
    values (Kp = P/8, Ki = I*1000/2048, Kd = D*4/1000 in the firmware's own units).
    ``torque_enabled`` False makes the joint limp.
    """

    torque_enabled: bool
    goal_angle: float
    max_speed: float
    max_torque: float
    p_gain: int
    i_gain: int
    d_gain: int

    @classmethod
    def limp(cls, angle: float, max_speed: float) -> DriveCommand:
        """The power-on command: torque off, goal at ``angle`` (shaft rad), speed cap in rad/s."""
        return cls(False, angle, max_speed, 0.0, 0, 0, 0)


class ShaftState(NamedTuple):
    """The measured state of the output shaft.

    ``angle`` in radians, ``velocity`` in rad/s (counter-clockwise positive), ``torque`` the
    motor's applied torque in N*m (signed like the velocity), ``moving`` whether the shaft is
    still travelling toward the goal, ``duty`` the PWM duty across the motor (signed fraction
    of the supply voltage) where the joint models it, else None.
    """

    angle: float
    velocity: float
    torque: float
    moving: bool
    duty: float | None = None


class JointModel(Protocol):
    """Moves one servo's output shaft."""

    def command(self, drive: DriveCommand) -> None:
        """Take a new drive command; it holds until the next one."""

    def state(self) -> ShaftState:
        """The shaft's state at the current simulated time."""


class World(Protocol):
    """Advances every joint of one bus together."""

    def advance(self, seconds: float) -> None:
        """Move simulated time forward by ``seconds`` (>= 0)."""
