"""The simulated camera: pinhole from the field of view, windows equal to the whole frame, the
marker quad where its link carries it, and the root link's pose."""

from __future__ import annotations

import math
from collections.abc import Iterator
from pathlib import Path

import cv2
import numpy as np
import pytest

from nicu_arm.kinematics import Kinematics
from nicu_arm.robot_config import load_robot
from nicu_arm.simulator.camera import CameraIntrinsics, ImageDegradation, SimulatedCamera
from nicu_arm.simulator.world import PyBulletWorld

POSE = {"r_arm_yaw": 0.0, "r_shoulder_pitch": -0.7, "r_shoulder_roll": -0.78, "r_elbow": -0.78}


@pytest.fixture
def world() -> Iterator[PyBulletWorld]:
    with PyBulletWorld(load_robot("nicu").urdf_path) as world:
        world.set_joint_angles(POSE)
        yield world


def _picture(path: Path) -> Path:
    """A black square on white with a white dot off its centre: easy to locate."""
    image = np.full((64, 64, 3), 255, np.uint8)
    image[16:48, 16:48] = 0
    cv2.imwrite(str(path), image)
    return path


def test_intrinsics_follow_the_vertical_field_of_view() -> None:
    camera = CameraIntrinsics(640, 480, 60.0)
    k = camera.matrix()
    assert k[1, 1] == pytest.approx(240 / math.tan(math.radians(30)))
    assert k[0, 0] == k[1, 1]
    assert (k[0, 2], k[1, 2]) == (319.5, 239.5)
    with pytest.raises(ValueError, match="field of view"):
        CameraIntrinsics(640, 480, 180.0)


def test_the_root_link_pose_is_its_urdf_frame_not_its_inertial_frame(world: PyBulletWorld) -> None:
    np.testing.assert_allclose(world.link_pose("base_link"), np.eye(4), atol=1e-9)
    robot = load_robot("nicu")
    expected = Kinematics.from_urdf(robot.urdf_path, "base_link", "head_camera", []).forward_frames(
        []
    )
    np.testing.assert_allclose(world.link_pose("head_camera"), expected, atol=1e-6)


def test_a_quad_appears_where_the_pinhole_projects_it(world: PyBulletWorld, tmp_path: Path) -> None:
    """A dark square carried in front of the camera is imaged around the projection of its
    centre (within a pixel), and the marker windows render the same pixels as the whole frame."""
    intrinsics = CameraIntrinsics(320, 240, 60.0)
    camera = SimulatedCamera(world, "head_camera", intrinsics)
    in_front = np.eye(4)
    in_front[:3, 3] = [-0.08, -0.05, 0.3]  # camera frame: left, up, 0.3 m ahead (clear of the arm)
    mount = camera.pose() @ in_front
    mount[:3, :3] = mount[:3, :3] @ np.diag([1.0, -1.0, -1.0])  # face the camera
    camera.add_quad("base_link", mount, 0.05, _picture(tmp_path / "square.png"))
    whole = camera.capture()
    expected = intrinsics.matrix() @ (in_front[:3, 3] / in_front[2, 3])
    x, y = np.round(expected[:2]).astype(int)
    near = whole[y - 30 : y + 31, x - 30 : x + 31].max(axis=2) < 60  # black: 17 px across
    dark = np.argwhere(near) + np.array([y - 30, x - 30])
    assert 200 < len(dark) < 400
    np.testing.assert_allclose(dark.mean(axis=0)[::-1], expected[:2], atol=1.0)
    windows, where = camera.capture_markers()
    assert len(where) == 1
    drawn = (windows != 255).any(axis=2)
    assert drawn.sum() > 100
    np.testing.assert_array_equal(windows[drawn], whole[drawn])


def test_noise_and_blur_change_the_frame_repeatably(world: PyBulletWorld) -> None:
    intrinsics = CameraIntrinsics(160, 120, 75.0)
    clean = SimulatedCamera(world, "head_camera", intrinsics).capture()
    noisy = [
        SimulatedCamera(world, "head_camera", intrinsics, ImageDegradation(3.0, 1.0, seed=4))
        .capture()
        .astype(int)
        for _ in range(2)
    ]
    np.testing.assert_array_equal(noisy[0], noisy[1])
    assert 1.0 < np.abs(noisy[0] - clean).mean() < 10.0


def test_the_camera_does_not_see_the_inside_of_its_head(world: PyBulletWorld) -> None:
    """The head the camera sits in is hidden; the top of the frame is background."""
    frame = SimulatedCamera(world, "head_camera", CameraIntrinsics(160, 120, 75.0)).capture()
    assert (frame[:20] == 255).all()
