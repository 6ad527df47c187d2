"""The simulated robot's camera, built from its robot config's ``camera:`` section.

The camera sits on the config's camera link in the simulated world and renders with PyBullet's
TinyRenderer (:mod:`nicu_arm.simulator.camera`); the hand link carries the config's marker, a
textured quad whose picture is drawn by OpenCV's ArUco module. Targets for ``reach --marker`` are
more markers placed in the scene. The camera's pose for the sensor comes from the robot's URDF (the
nominal one: a reality gap perturbs the arm, not the head).
"""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING

import cv2
import numpy as np

from nicu_arm.camera_config import CameraConfig
from nicu_arm.errors import CameraError
from nicu_arm.kinematics import Kinematics
from nicu_arm.robot_config import RobotConfig
from nicu_arm.simulator import CameraIntrinsics, ImageDegradation, PyBulletWorld, SimulatedCamera
from nicu_arm.vision.detection import MarkerDetector, Regions
from nicu_arm.vision.intrinsics import BoardSpec
from nicu_arm.vision.markers import MarkerSpec
from nicu_arm.vision.sensor import CameraHandSensor, marker_mount, marker_spec

if TYPE_CHECKING:
    from hal.virtual.bus import VirtualBus
    from nicu_arm.simulator import VirtualHardware

__all__ = [
    "SimCameraRig",
    "camera_config",
    "camera_intrinsics",
    "camera_rig",
    "sim_camera_sensor",
    "urdf_camera_pose",
]


def camera_config(robot: RobotConfig) -> CameraConfig:
    """The robot's camera section; a :class:`CameraError` saying what to add if it has none."""
    if robot.camera is None:
        raise CameraError(
            f"robot {robot.name!r} has no camera",
            hint=f"add a camera: section (a camera link and its image settings) to {robot.source}",
        )
    return robot.camera


def camera_intrinsics(config: CameraConfig) -> CameraIntrinsics:
    """The pinhole of the config's image settings (focal length from the vertical FOV)."""
    return CameraIntrinsics(config.width, config.height, config.vertical_fov_deg)


def urdf_camera_pose(robot: RobotConfig) -> np.ndarray:
    """The camera's optical frame in the base frame by the robot's URDF, (4, 4), metres."""
    link = camera_config(robot).link
    return Kinematics.from_urdf(robot.urdf_path, robot.base_link, link, []).forward_frames([])


class SimCameraRig:
    """The camera of a simulated ``robot`` in ``world``, with the hand's marker on its hand link.

    :meth:`capture` renders for detection (only around the markers), :meth:`view` the whole
    frame. :meth:`place_marker` adds a target marker to the scene. :meth:`close` removes the
    marker pictures' scratch directory.
    """

    def __init__(self, robot: RobotConfig, world: PyBulletWorld, seed: int = 0) -> None:
        config = camera_config(robot)
        self.robot = robot
        self.intrinsics = camera_intrinsics(config)
        self.camera = SimulatedCamera(
            world,
            config.link,
            self.intrinsics,
            ImageDegradation(config.noise_std, config.blur_sigma_px, seed),
        )
        self.marker = marker_spec(config.marker)
        self._scratch = Path(tempfile.mkdtemp(prefix="nicu-arm-camera-"))
        self.camera.add_quad(
            robot.hand_link,
            marker_mount(config.marker),
            self.marker.printed_side_m,
            self.marker.write_picture(self._scratch / f"marker-{self.marker.marker_id}.png"),
        )

    def capture(self) -> tuple[np.ndarray, Regions]:
        return self.camera.capture_markers()

    def view(self) -> np.ndarray:
        return self.camera.capture()

    def place_marker(self, marker: MarkerSpec, position: np.ndarray) -> None:
        """Put ``marker`` in the scene with its centre at ``position`` (m, base frame), its face
        turned to the camera and its picture upright in the image."""
        camera = self.camera.pose()
        centre = np.asarray(position, dtype=float)
        normal = camera[:3, 3] - centre
        if np.linalg.norm(normal) < 1e-6:
            raise CameraError(f"a marker at {centre.tolist()} would sit on the camera")
        normal /= np.linalg.norm(normal)
        right = np.cross(-camera[:3, 1], normal)  # the image's up is the camera's -y
        if np.linalg.norm(right) < 1e-6:
            right = camera[:3, 0].copy()
        right /= np.linalg.norm(right)
        mount = np.eye(4)
        mount[:3, :3] = np.column_stack([right, np.cross(normal, right), normal])
        mount[:3, 3] = centre
        picture = marker.write_picture(self._scratch / f"target-{marker.marker_id}.png")
        self.camera.add_quad(self.robot.base_link, mount, marker.printed_side_m, picture)

    def hold_board(self, board: BoardSpec) -> None:
        """Put a ChArUco ``board`` in the hand, 5 mm in front of the hand's marker (which it
        hides), for calibrating the intrinsics."""
        mount = marker_mount(camera_config(self.robot).marker)
        mount[:3, 3] += 0.005 * mount[:3, 2]
        path = self._scratch / "board.png"
        if not cv2.imwrite(str(path), board.picture()):
            raise CameraError(f"could not write the board picture {path}")
        self.camera.add_quad(self.robot.hand_link, mount, board.printed_side_m, path)

    def close(self) -> None:
        shutil.rmtree(self._scratch, ignore_errors=True)


def camera_rig(hardware: VirtualHardware) -> SimCameraRig:
    """The camera rig of a simulated robot, built the first time it is asked for and closed with
    the robot."""
    return hardware.attachment(
        "camera", lambda: SimCameraRig(hardware.robot, hardware.pybullet_world())
    )


def sim_camera_sensor(
    robot: RobotConfig, rig: SimCameraRig, bus: VirtualBus | None = None
) -> CameraHandSensor:
    """The camera hand sensor of a simulated robot: the rig's frames, its pinhole, the camera
    pose by the URDF. A marker not found is looked for again in ``bus``'s simulated time; with
    no bus nothing moves between two looks, so the sensor gives up at once."""
    config = camera_config(robot)
    detector = MarkerDetector(config.marker.dictionary, rig.intrinsics.matrix())
    pose, mount = urdf_camera_pose(robot), marker_mount(config.marker)
    name = "the simulated camera"
    if bus is None:
        return CameraHandSensor(rig, detector, rig.marker, mount, pose, camera_name=name)
    return CameraHandSensor(
        rig,
        detector,
        rig.marker,
        mount,
        pose,
        camera_name=name,
        wait=bus.wait,
        clock=lambda: bus.now,
    )
