"""``nicu-arm calibrate-camera``: where the camera is on the robot, and (``--intrinsics``) the
camera itself."""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

from nicu_arm.backends import Session, open_session
from nicu_arm.cli.options import (
    add_port_arguments,
    add_robot_argument,
    add_world_arguments,
    robot_and_port,
    world_port,
)
from nicu_arm.errors import CameraError, UsageError
from nicu_arm.extras import require_extra
from nicu_arm.robot_config import RobotConfig
from nicu_arm.simulator import is_sim_port

__all__ = ["register", "run"]

BOARD_PERIOD_S = 0.5  # a real camera: a frame every half second while the board is moved


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = subparsers.add_parser(
        "calibrate-camera",
        help="find where the camera is in the robot's base frame (and, --intrinsics, calibrate "
        "the camera itself from a ChArUco board)",
        description=(
            "The arm moves its learned joints through --postures postures (seeded, in the "
            "middle of the learning ranges; the wrist and gripper at home). At each one the "
            "camera finds the hand's ArUco marker (the robot config's camera.marker) and its "
            "centre in the camera's optical frame (x right, y down, z along the line of "
            "sight), and forward kinematics of the measured joints puts the marker in the "
            "base frame (metres). A rigid registration of the two point sets (OpenCV "
            "estimateAffine3D, rotation forced) is the camera's pose; its RMS residual is "
            "reported in mm and the result saved beside the joint calibration "
            "($NICU_ARM_HOME/calibration/ROBOT-BACKEND-camera.yaml), where `--sensor camera` "
            "finds it on a real robot. A real camera needs its intrinsics first: "
            "--intrinsics, with a ChArUco board (6 x 6 squares of 25 mm, 18 mm DICT_5X5_100 "
            "markers) moved in front of the camera, saves them as "
            "ROBOT-BACKEND-intrinsics.yaml. On --backend sim the arm holds the board and the "
            "simulated camera's own pinhole is the reference; the camera's pose for --sensor "
            "camera on the simulator always comes from the URDF."
        ),
    )
    add_robot_argument(parser)
    add_port_arguments(parser)
    add_world_arguments(parser, faults=False)
    parser.add_argument(
        "--camera",
        metavar="CAM",
        help="a real robot's camera for cv2.VideoCapture: an index (0) or a device path "
        "(/dev/video0); required on a serial port, not used on the simulator",
    )
    parser.add_argument(
        "--intrinsics",
        action="store_true",
        help="calibrate the camera's intrinsics from a ChArUco board instead (see above)",
    )
    parser.add_argument(
        "--postures",
        type=int,
        default=20,
        metavar="N",
        help="postures for the registration (default: 20), or board views for --intrinsics",
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the postures (default: 0)")
    parser.add_argument(
        "--calibration", type=Path, help="joint calibration file (default: the backend's)"
    )
    parser.add_argument(
        "--out", type=Path, help="where to save (default: beside the joint calibration)"
    )
    parser.set_defaults(run=run)


def _report(text: str) -> None:
    print(text, file=sys.stderr)


def run(args: argparse.Namespace) -> int:
    require_extra("camera", "calibrate-camera")
    from nicu_arm.vision.camera_files import camera_path, intrinsics_path

    robot, port = robot_and_port(args)
    port = world_port(port, args)
    simulated = is_sim_port(port)
    if simulated and args.camera is not None:
        raise UsageError("--camera opens a real camera; the simulator has its own: drop --camera")
    if not simulated and args.camera is None:
        raise UsageError("a real robot needs --camera CAM (an index such as 0, or /dev/video0)")
    minimum = 5 if args.intrinsics else 6
    if args.postures < minimum:
        raise UsageError(f"--postures must be at least {minimum}, got {args.postures}")
    if robot.camera is None:
        raise UsageError(f"robot {robot.name!r} has no camera: add a camera: section to its config")
    backend = "sim" if simulated else "serial"
    with open_session(
        robot, port, calibration_file=args.calibration, sensor="kinematic"
    ) as session:
        if args.intrinsics:
            out = args.out or intrinsics_path(robot.name, backend)
            _intrinsics(args, robot, session, out)
        else:
            out = args.out or camera_path(robot.name, backend)
            _placement(args, robot, session, out)
    print(f"saved: {out}")
    return 0


def _intrinsics(args: argparse.Namespace, robot: RobotConfig, session: Session, out: Path) -> None:
    from nicu_arm.vision.camera_files import CameraIntrinsicsFile
    from nicu_arm.vision.intrinsics import BOARD, board_corners, fit_intrinsics
    from nicu_arm.vision.placement import placement_postures
    from nicu_arm.vision.sim_camera import camera_intrinsics, camera_rig
    from nicu_arm.vision.video import VideoCamera

    assert robot.camera is not None
    images: list[np.ndarray] = []
    if args.camera is None:  # the simulator: the arm shows the board to the camera
        rig = camera_rig(session.simulator)
        rig.hold_board(BOARD)
        for index, posture in enumerate(placement_postures(robot, args.postures, args.seed)):
            _report(f"view {index + 1}/{args.postures}")
            session.arm.move(session.arm.with_learned(posture))
            images.append(rig.view())
        device = "sim"
    else:
        camera = VideoCamera(args.camera, robot.camera.width, robot.camera.height)
        try:
            _report(
                f"move the ChArUco board in front of the camera: {args.postures} views with the "
                "board are taken, one every half second"
            )
            deadline = time.monotonic() + 60 + args.postures * 5 * BOARD_PERIOD_S
            while len(images) < args.postures:
                if time.monotonic() > deadline:
                    raise CameraError(f"only {len(images)} board views before the time ran out")
                image = camera.view()
                if board_corners(image) is not None:
                    images.append(image)
                    _report(f"view {len(images)}/{args.postures}")
                time.sleep(BOARD_PERIOD_S)
        finally:
            camera.close()
        device = args.camera
    fit = fit_intrinsics(images)
    k = fit.camera_matrix
    print(
        f"intrinsics from {fit.views} of {fit.offered} views: fx {k[0, 0]:.1f}, fy {k[1, 1]:.1f},"
        f" cx {k[0, 2]:.1f}, cy {k[1, 2]:.1f} px; RMS reprojection {fit.rms_px:.3f} px"
    )
    if args.camera is None:
        truth = camera_intrinsics(robot.camera).matrix()
        print(
            f"simulated pinhole: f {truth[0, 0]:.1f}, cx {truth[0, 2]:.1f}, cy {truth[1, 2]:.1f} "
            f"px (fx off by {100 * (k[0, 0] / truth[0, 0] - 1):+.2f} %)"
        )
    height, width = images[0].shape[:2]
    CameraIntrinsicsFile(
        device=device,
        width=width,
        height=height,
        camera_matrix=k.tolist(),
        distortion=fit.distortion.tolist(),
        rms_px=fit.rms_px,
        frames=fit.views,
    ).save(out)


def _placement(args: argparse.Namespace, robot: RobotConfig, session: Session, out: Path) -> None:
    from nicu_arm.vision.camera_files import (
        CameraIntrinsicsFile,
        CameraPlacement,
        intrinsics_path,
        load_intrinsics,
    )
    from nicu_arm.vision.detection import MarkerDetector
    from nicu_arm.vision.placement import measure_placement, placement_postures
    from nicu_arm.vision.sensor import FrameSource
    from nicu_arm.vision.sim_camera import camera_intrinsics, camera_rig, urdf_camera_pose
    from nicu_arm.vision.video import VideoCamera

    assert robot.camera is not None
    source: FrameSource
    camera: VideoCamera | None = None
    if args.camera is None:
        pinhole = camera_intrinsics(robot.camera)
        intrinsics = CameraIntrinsicsFile(
            device="sim",
            width=pinhole.width,
            height=pinhole.height,
            camera_matrix=pinhole.matrix().tolist(),
            distortion=[0.0] * 5,
            rms_px=0.0,
            frames=0,
        )
        source = camera_rig(session.simulator)
    else:
        intrinsics = load_intrinsics(intrinsics_path(robot.name, "serial"))
        camera = VideoCamera(args.camera, intrinsics.width, intrinsics.height)
        source = camera
    detector = MarkerDetector(
        robot.camera.marker.dictionary, intrinsics.matrix(), np.array(intrinsics.distortion)
    )
    try:
        placement = measure_placement(
            session.arm,
            robot,
            source,
            detector,
            placement_postures(robot, args.postures, args.seed),
            progress=lambda i, n: _report(f"posture {i + 1}/{n}"),
        )
    finally:
        if camera is not None:
            camera.close()
    residuals = placement.residuals_mm
    print(
        f"camera placed from {len(residuals)} of {placement.tried} postures: residual RMS "
        f"{placement.residual_mm:.2f} mm, max {residuals.max():.2f} mm (scale of a similarity "
        f"fit {placement.scale:.4f})"
    )
    position = placement.pose[:3, 3]
    print("camera at (" + ", ".join(f"{v:+z.4f}" for v in position) + ") m, base frame")
    if args.camera is None:
        urdf = urdf_camera_pose(robot)
        turn = placement.pose[:3, :3].T @ urdf[:3, :3]
        angle = math.degrees(math.acos(max(-1.0, min(1.0, (np.trace(turn) - 1) / 2))))
        print(
            f"the URDF's camera is {np.linalg.norm(urdf[:3, 3] - position) * 1000:.2f} mm and "
            f"{angle:.2f} deg from it"
        )
    CameraPlacement(
        robot=robot.name,
        backend="sim" if args.camera is None else "serial",
        device=intrinsics.device if args.camera is None else args.camera,
        pose=placement.pose.tolist(),
        residual_mm=placement.residual_mm,
        postures=len(residuals),
        intrinsics=intrinsics,
    ).save(out)
