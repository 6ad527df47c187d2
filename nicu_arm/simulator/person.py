"""The simulated person who moves the limp arm during ``nicu-arm calibrate --backend sim``.

On the real arm a person places the arm in the zero pose and moves each joint through its range
by hand, with torque off. On the simulator this class does the same by setting the PyBullet
joints (a teleport, as a hand would hold them), while the calibration procedure reads the ticks
over the bus exactly as on hardware. It knows the URDF's joint angles, which the procedure does
not: that is what makes the calibration's recovery of the hidden mounting offsets a real test.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from nicu_arm.robot_config import RobotConfig

if TYPE_CHECKING:
    from nicu_arm.simulator.world import PyBulletWorld

__all__ = ["SimulatedPerson"]


class SimulatedPerson:
    """Moves the simulated arm: zero pose, then each joint to both mechanical ends.

    ``margin`` (radians) is how far past the robot config's limits the person pushes each joint,
    within the URDF's limits (the mechanical stops); ``step`` (radians) the spacing of readings.
    """

    def __init__(
        self,
        robot: RobotConfig,
        world: PyBulletWorld,
        *,
        margin: float = math.radians(5.0),
        step: float = math.radians(3.0),
    ) -> None:
        self._robot = robot
        self._world = world
        self._margin = margin
        self._step = step

    def _pose(self, moved: str | None = None, angle: float = 0.0) -> dict[str, float]:
        pose = {j.urdf_joint: 0.0 for j in self._robot.joints}
        if moved is not None:
            pose[moved] = angle
        return pose

    def zero_pose(self) -> None:
        self._world.set_joint_angles(self._pose())

    def sweep(self, sample: Callable[[], object]) -> None:
        """Move each joint through its range, calling ``sample`` (the procedure's reading of
        the ticks) at every pose."""
        for joint in self._robot.joints:
            stop_low, stop_high = self._world.joint_limits(joint.urdf_joint)
            low = max(stop_low, joint.limits[0] - self._margin)
            high = min(stop_high, joint.limits[1] + self._margin)
            count = max(2, math.ceil((high - low) / self._step) + 1)
            for angle in (*np.linspace(0.0, low, count), *np.linspace(low, high, 2 * count), 0.0):
                self._world.set_joint_angles(self._pose(joint.urdf_joint, float(angle)))
                sample()
        self.zero_pose()
