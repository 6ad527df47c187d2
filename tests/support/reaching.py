"""Goals for reaching tests: points the NICU hand reaches by construction."""

from __future__ import annotations

import numpy as np

from nicu_arm.learning.run_setup import ground_truth
from nicu_arm.robot_config import load_robot


def reachable_goal(seed: int = 5) -> list[float]:
    """A point the NICU hand reaches: forward kinematics of joints inside the ranges."""
    robot = load_robot("nicu")
    ranges = np.array([j.limits for j in robot.learn_joints])
    rng = np.random.default_rng(seed)
    q = ranges[:, 0] + rng.uniform(0.25, 0.75, len(ranges)) * (ranges[:, 1] - ranges[:, 0])
    return [round(float(v), 4) for v in ground_truth(robot)(q)]
