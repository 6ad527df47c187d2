"""The learner's view of an :class:`~nicu_arm.arm.Arm`: only the learned joints, only positions.

The learner commands the robot config's ``learn`` joints (radians); the other servo joints (wrist,
gripper) stay at home. Exploration targets are **saturated** at the safety limits, never
rejected, and the hand position the Arm senses is all that comes back.
"""

from __future__ import annotations

import numpy as np

from nicu_arm.arm import Arm

__all__ = ["LearnedJoints"]


class LearnedJoints:
    """A :class:`~nicu_arm.learning.environment.BabblingArm` over an :class:`Arm`.

    ``joint_ranges`` are the safety limits (config ∩ calibration) of the learned joints,
    ``home`` the robot config's home posture of those joints, both in radians.
    """

    def __init__(self, arm: Arm) -> None:
        robot = arm.robot
        self._arm = arm
        self._columns = [i for i, joint in enumerate(robot.joints) if joint.learn]
        self._full_home = np.array([robot.home[j.name] for j in robot.joints])
        self.joint_names = [robot.joints[i].name for i in self._columns]
        self.joint_ranges = arm.policy.limits[self._columns].copy()
        self.home = self._full_home[self._columns].copy()

    def move(self, q: np.ndarray) -> np.ndarray:
        """Move the learned joints to ``q`` (radians); the measured hand position, metres."""
        target = self._full_home.copy()
        target[self._columns] = q
        return self._arm.move(target, limits="saturate").position
