"""Where the camera is on the robot: marker positions seen by the camera registered to where
the robot's forward kinematics puts the marker.

The arm moves the learned joints through a seeded set of postures inside the middle of their
learning ranges (the wrist and gripper at home). At each posture the camera finds the hand's
marker and its centre in the camera's optical frame (ArUco + IPPE); the measured joints give the
marker's centre in the base frame (URDF forward kinematics of the hand link, times the marker's
mount). The rigid transform between the two point sets, OpenCV's ``estimateAffine3D`` with the
rotation forced (Umeyama's least squares; its scale is reported and left out of the pose), is
the camera's pose in the base frame; the residual says how well the two agree (mm, RMS): the
detection's noise plus whatever the URDF gets wrong about the arm.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass

import cv2
import numpy as np

from nicu_arm.arm import Arm
from nicu_arm.errors import CameraError, SafetyLimitError
from nicu_arm.kinematics import Kinematics
from nicu_arm.robot_config import RobotConfig
from nicu_arm.vision.detection import MarkerDetector
from nicu_arm.vision.sensor import FrameSource, marker_mount, marker_spec
from nicu_arm.vision.sim_camera import camera_config

__all__ = ["Placement", "measure_placement", "placement_postures", "register_points"]

_log = logging.getLogger(__name__)

MIN_POINTS = 6
"""Fewest marker sightings a placement is computed from."""


@dataclass(frozen=True)
class Placement:
    """The camera's optical frame in the base frame, ``pose`` (4, 4), metres; the residual of
    each registered point (mm), the scale the similarity fit found (1 for a perfect depth), and
    how many postures were tried."""

    pose: np.ndarray
    residuals_mm: np.ndarray
    scale: float
    tried: int

    @property
    def residual_mm(self) -> float:
        """RMS distance of the registered points, mm."""
        return float(np.sqrt(np.mean(self.residuals_mm**2)))


def placement_postures(robot: RobotConfig, count: int, seed: int = 0) -> np.ndarray:
    """``count`` learned-joint postures (count, n) radians, uniform in the middle 80 % of the
    learning ranges, seeded."""
    ranges = np.array([j.limits for j in robot.learn_joints])
    low = ranges[:, 0] + 0.1 * (ranges[:, 1] - ranges[:, 0])
    high = ranges[:, 1] - 0.1 * (ranges[:, 1] - ranges[:, 0])
    return np.random.default_rng(seed).uniform(low, high, size=(count, len(ranges)))


def register_points(camera: np.ndarray, base: np.ndarray) -> tuple[np.ndarray, float]:
    """The rigid pose (4, 4) taking points in the camera frame (N, 3) onto the same points in
    the base frame (N, 3), and the scale a similarity fit would add (see the module docstring)."""
    fit, scale = cv2.estimateAffine3D(
        np.asarray(camera, dtype=np.float64),
        np.asarray(base, dtype=np.float64),
        force_rotation=True,
    )
    rotation = np.asarray(fit)[:, :3]  # the rotation; the fit is base = scale * R @ camera + t
    pose = np.eye(4)
    pose[:3, :3] = rotation
    pose[:3, 3] = base.mean(axis=0) - rotation @ camera.mean(axis=0)
    return pose, float(scale)


def measure_placement(
    arm: Arm,
    robot: RobotConfig,
    source: FrameSource,
    detector: MarkerDetector,
    postures: np.ndarray,
    progress: Callable[[int, int], None] | None = None,
) -> Placement:
    """Move ``arm`` through ``postures`` (see :func:`placement_postures`) and register the
    marker's camera-frame centres to its forward-kinematics centres; a :class:`CameraError`
    when the camera saw it fewer than :data:`MIN_POINTS` times."""
    config = camera_config(robot)
    marker = marker_spec(config.marker)
    mount = marker_mount(config.marker)
    chain = Kinematics.from_robot(robot).chain_joint_names
    names = [j.urdf_joint for j in robot.joints]
    columns = [names.index(name) for name in chain]
    kinematics = Kinematics.from_robot(robot, chain)
    seen_camera, seen_base = [], []
    for index, posture in enumerate(postures):
        if progress is not None:
            progress(index, len(postures))
        try:
            joints = arm.move(arm.with_learned(posture)).joints
        except SafetyLimitError as error:  # a posture the collision check refuses: skip it
            _log.info("posture %d refused: %s", index, error)
            continue
        image, regions = source.capture()
        found = detector.find(image, marker, regions)
        if found is None:
            _log.info("posture %d: marker %d not seen", index, marker.marker_id)
            continue
        seen_camera.append(found.position)
        seen_base.append((kinematics.forward_frames(joints[columns]) @ mount)[:3, 3])
    if len(seen_camera) < MIN_POINTS:
        raise CameraError(
            f"the camera saw marker {marker.marker_id} in {len(seen_camera)} of {len(postures)} "
            f"postures, fewer than {MIN_POINTS}",
            hint="check that the camera sees the hand (reach --render with --sensor camera "
            "shows its view) and that the marker is the robot config's",
        )
    camera_points, base_points = np.array(seen_camera), np.array(seen_base)
    pose, scale = register_points(camera_points, base_points)
    moved = camera_points @ pose[:3, :3].T + pose[:3, 3]
    residuals = np.linalg.norm(moved - base_points, axis=1) * 1000
    return Placement(pose, residuals, scale, len(postures))
