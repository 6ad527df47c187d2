"""``reach --marker ID``: a goal the camera sees, and the camera's picture for ``--render``.

The goal is the centre of marker ``ID`` (the robot's camera marker dictionary and size) as the
camera sees it, in metres in the base frame, moved ``--standoff M`` metres out of the marker's
face (along its normal, towards whoever sees it). On the simulator ``--target-at X Y Z`` first
puts that marker in the scene, its face turned to the camera.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from nicu_arm.backends import Session
from nicu_arm.cli.options import seeing_sensors, sees_markers
from nicu_arm.errors import UsageError
from nicu_arm.extras import require_extra
from nicu_arm.robot_config import RobotConfig
from nicu_arm.simulator import is_sim_port

if TYPE_CHECKING:
    from nicu_arm.vision.markers import MarkerSpec

__all__ = [
    "add_marker_arguments",
    "check_marker_arguments",
    "marker_goal",
    "save_camera_picture",
]


def add_marker_arguments(parser: argparse.ArgumentParser) -> None:
    """``--marker ID``, ``--target-at X Y Z`` and ``--standoff M``."""
    parser.add_argument(
        "--marker",
        type=int,
        metavar="ID",
        help="with --sensor camera: reach the ArUco marker ID the camera sees (the robot's "
        "camera marker dictionary and size) instead of X Y Z",
    )
    parser.add_argument(
        "--target-at",
        type=float,
        nargs=3,
        metavar=("X", "Y", "Z"),
        help="simulator only, with --marker: put the marker in the scene at X Y Z (metres, base "
        "frame), its face turned to the camera",
    )
    parser.add_argument(
        "--standoff",
        type=float,
        default=0.0,
        metavar="M",
        help="with --marker: stop M metres short of the marker, out of its face along its "
        "normal (default: 0)",
    )


def check_marker_arguments(
    args: argparse.Namespace, robot: RobotConfig, port: str
) -> MarkerSpec | None:
    """The target marker ``--marker`` names (``None`` without it); usage errors for options
    that do not go together."""
    if args.marker is None:
        if args.target_at is not None or args.standoff != 0.0:
            raise UsageError("--target-at and --standoff need --marker ID")
        return None
    if not sees_markers(args.sensor):
        raise UsageError(f"--marker needs --sensor {seeing_sensors()} (it finds the marker)")
    if args.file is not None or any(v is not None for v in (args.x, args.y, args.z)):
        raise UsageError("give either --marker ID or a goal (X Y Z or --file), not both")
    if not math.isfinite(args.standoff) or args.standoff < 0:
        raise UsageError(f"--standoff must be >= 0 metres, got {args.standoff}")
    if args.target_at is not None:
        if not is_sim_port(port):
            raise UsageError("--target-at places a marker in the simulator: it needs --backend sim")
        if not all(math.isfinite(v) for v in args.target_at):
            raise UsageError(f"--target-at {args.target_at} is not a finite point (metres)")
    if robot.camera is None:
        raise UsageError(f"robot {robot.name!r} has no camera: add a camera: section to its config")
    require_extra("camera", "--marker")
    from nicu_arm.vision.markers import MarkerSpec  # OpenCV, only when seeing

    hand = robot.camera.marker
    if args.marker == hand.marker_id:
        raise UsageError(f"marker {args.marker} is the one on the hand: pick another --marker ID")
    try:
        return MarkerSpec(hand.dictionary, args.marker, hand.size_m)
    except ValueError as error:
        raise UsageError(f"--marker {args.marker}: {error}") from None


def marker_goal(args: argparse.Namespace, session: Session, marker: MarkerSpec) -> np.ndarray:
    """The goal (3,), metres, base frame: the marker's centre moved ``--standoff`` out of it."""
    from nicu_arm.vision.sensor import CameraHandSensor
    from nicu_arm.vision.sim_camera import camera_rig

    if args.target_at is not None:
        camera_rig(session.simulator).place_marker(marker, np.array(args.target_at, dtype=float))
    sensor = session.arm.sensor
    assert isinstance(sensor, CameraHandSensor)
    pose = sensor.marker_pose(marker)
    return np.asarray(pose[:3, 3] + args.standoff * pose[:3, 2], dtype=float)


def save_camera_picture(session: Session, path: Path, target: MarkerSpec | None) -> None:
    """The camera's whole view now, with the hand's marker (and ``target``) drawn, to ``path``."""
    from nicu_arm.vision.sensor import CameraHandSensor, save_picture

    sensor = session.arm.sensor
    assert isinstance(sensor, CameraHandSensor)
    markers = [sensor.marker] + ([] if target is None else [target])
    save_picture(sensor.picture(markers), path)
