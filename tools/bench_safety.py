"""Time of the safety checks on every move: collision check, limits, waypoints.

Run from the repository root:

    python tools/bench_safety.py [--robot nicu] [--checks 2000]
"""

from __future__ import annotations

import argparse
import time
from itertools import pairwise

import numpy as np

from nicu_arm.calibration import nominal_sim_calibration
from nicu_arm.collision import CollisionChecker
from nicu_arm.robot_config import load_robot
from nicu_arm.safety import SafetyPolicy
from tools.help_text import description


def main() -> None:
    parser = argparse.ArgumentParser(description=description(__doc__))
    parser.add_argument("--robot", default="nicu", help="robot name or YAML (default: nicu)")
    parser.add_argument(
        "--checks", type=int, default=2000, help="random targets checked (default: 2000)"
    )
    args = parser.parse_args()
    robot = load_robot(args.robot)
    calibration = nominal_sim_calibration(robot)
    with CollisionChecker(robot) as checker:
        policy = SafetyPolicy(robot, calibration, checker)
        rng = np.random.default_rng(0)
        targets = rng.uniform(
            policy.limits[:, 0], policy.limits[:, 1], (args.checks, len(robot.joints))
        )
        started = time.perf_counter()
        for target in targets:
            policy.check_collisions([target])
        collision = (time.perf_counter() - started) / args.checks
        started = time.perf_counter()
        for previous, target in pairwise(targets):
            policy.check_limits(target)
            policy.waypoints(previous, target)
        limits = (time.perf_counter() - started) / (args.checks - 1)
    print(
        f"{robot.name}: collision check {collision * 1e6:.1f} µs per configuration; "
        f"limits + waypoints {limits * 1e6:.1f} µs per move ({args.checks} random targets)"
    )


if __name__ == "__main__":
    main()
