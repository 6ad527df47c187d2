"""A joint model for firmware tests: its motor always pushes with the whole torque cap."""

from __future__ import annotations

import math

from hal.virtual.joint_model import DriveCommand, ShaftState


class PushingJoint:
    """A JointModel whose motor always applies its whole torque cap, clockwise.

    ``reaches_goal`` False: blocked by an obstacle, the shaft never arrives (``moving`` while
    driven). True: it arrived but holds a load as heavy as the cap (no overload, only heat).
    """

    def __init__(self, reaches_goal: bool = False) -> None:
        self.reaches_goal = reaches_goal
        self.drive: DriveCommand | None = None

    def command(self, drive: DriveCommand) -> None:
        self.drive = drive

    def state(self) -> ShaftState:
        d = self.drive
        driving = d is not None and d.torque_enabled and d.max_torque > 0
        torque = -d.max_torque if d is not None and driving else 0.0
        return ShaftState(math.pi, 0.0, torque, moving=driving and not self.reaches_goal)
