"""Print goals for ``nicu-arm reach --file``: hand positions of random joint angles inside the
middle of a robot's learning ranges, by the robot's URDF forward kinematics (metres, base frame).

    python -m tools.goals --robot nicu --count 100 --seed 42 > goals.csv
"""

from __future__ import annotations

import argparse

import numpy as np

from nicu_arm.learning.run_setup import ground_truth
from nicu_arm.robot_config import load_robot


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robot", default="nicu")
    parser.add_argument("--count", type=int, default=100)
    parser.add_argument("--seed", type=int, default=42)
    parser.add_argument(
        "--margin", type=float, default=0.1, help="fraction of each range left out at both ends"
    )
    args = parser.parse_args(argv)
    robot = load_robot(args.robot)
    ranges = np.array([j.limits for j in robot.learn_joints])
    rng = np.random.default_rng(args.seed)
    unit = rng.uniform(args.margin, 1 - args.margin, (args.count, len(ranges)))
    for x, y, z in ground_truth(robot)(ranges[:, 0] + unit * (ranges[:, 1] - ranges[:, 0])):
        print(f"{x:.5f},{y:.5f},{z:.5f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
