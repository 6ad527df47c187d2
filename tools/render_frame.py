"""Render the NICU in its home pose with the base frame's axes drawn: docs/base_frame.png.

x (red) forward, y (green) to the robot's left, z (blue) up, from the URDF root link
``base_link`` at the torso centre; each axis bar is 0.45 m long, so it shows outside the torso.
Run from the repository root:

    python tools/render_frame.py [--out docs/base_frame.png]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import pybullet as p

from nicu_arm.robot_config import load_robot
from nicu_arm.simulator import CameraView, PyBulletWorld, render_png
from tools.help_text import description

AXIS_LENGTH = 0.45  # m
AXIS_THICKNESS = 0.006  # m
COLOURS = {0: (0.9, 0.1, 0.1, 1.0), 1: (0.1, 0.7, 0.1, 1.0), 2: (0.1, 0.2, 0.9, 1.0)}


def add_axis(world: PyBulletWorld, axis: int) -> None:
    """A thin visual-only bar from the origin along ``axis`` (0 = x, 1 = y, 2 = z)."""
    half = [AXIS_THICKNESS] * 3
    half[axis] = AXIS_LENGTH / 2
    centre = [0.0, 0.0, 0.0]
    centre[axis] = AXIS_LENGTH / 2
    visual = p.createVisualShape(
        p.GEOM_BOX, halfExtents=half, rgbaColor=COLOURS[axis], physicsClientId=world.client_id
    )
    p.createMultiBody(
        baseMass=0.0,
        baseVisualShapeIndex=visual,
        basePosition=centre,
        physicsClientId=world.client_id,
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=description(__doc__))
    parser.add_argument(
        "--out",
        type=Path,
        default=Path("docs/base_frame.png"),
        help="PNG to write (default: docs/base_frame.png)",
    )
    args = parser.parse_args()
    robot = load_robot("nicu")
    with PyBulletWorld(robot.urdf_path) as world:
        world.set_joint_angles({j.urdf_joint: robot.home[j.name] for j in robot.joints})
        for axis in range(3):
            add_axis(world, axis)
        view = CameraView(target=(0.05, -0.05, 0.1), distance=1.2, yaw=120.0, pitch=-20.0)
        render_png(world, args.out, 800, 600, view)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
