"""The camera hand sensor of a real robot: the camera, intrinsics and pose that
``nicu-arm calibrate-camera`` saved beside the joint calibration."""

from __future__ import annotations

import numpy as np

from nicu_arm.robot_config import RobotConfig
from nicu_arm.vision.camera_files import camera_path, load_placement
from nicu_arm.vision.detection import MarkerDetector
from nicu_arm.vision.sensor import CameraHandSensor, marker_mount, marker_spec
from nicu_arm.vision.sim_camera import camera_config
from nicu_arm.vision.video import VideoCamera

__all__ = ["real_camera_sensor"]


def real_camera_sensor(robot: RobotConfig, backend: str) -> CameraHandSensor:
    """The sensor of ``robot``'s camera on ``backend`` (its placement file must exist); it
    opens the camera the placement was measured with, and releases it on close."""
    config = camera_config(robot)
    placement = load_placement(camera_path(robot.name, backend))
    intrinsics = placement.intrinsics
    camera = VideoCamera(placement.device, intrinsics.width, intrinsics.height)
    detector = MarkerDetector(
        config.marker.dictionary, intrinsics.matrix(), np.array(intrinsics.distortion)
    )
    return CameraHandSensor(
        camera,
        detector,
        marker_spec(config.marker),
        marker_mount(config.marker),
        placement.matrix(),
        release=camera.close,
        camera_name=f"camera {placement.device}",
    )
