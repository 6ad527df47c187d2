"""The rigid registration behind calibrate-camera, and OpenCV loaded only when a camera is."""

from __future__ import annotations

import cv2
import numpy as np

from nicu_arm.robot_config import load_robot
from nicu_arm.vision.placement import placement_postures, register_points


def test_a_known_camera_pose_comes_back_from_noisy_points() -> None:
    rng = np.random.default_rng(2)
    pose = np.eye(4)
    pose[:3, :3] = cv2.Rodrigues(np.array([-2.2, 0.1, -0.6]))[0]
    pose[:3, 3] = [0.05, -0.03, 0.27]
    in_camera = rng.uniform([-0.2, -0.2, 0.3], [0.2, 0.2, 0.5], size=(20, 3))
    in_base = in_camera @ pose[:3, :3].T + pose[:3, 3] + rng.normal(0, 0.0005, (20, 3))
    found, scale = register_points(in_camera, in_base)
    np.testing.assert_allclose(found[:3, :3] @ found[:3, :3].T, np.eye(3), atol=1e-9)
    assert np.linalg.norm(found[:3, 3] - pose[:3, 3]) < 0.002
    assert np.linalg.norm(cv2.Rodrigues(found[:3, :3] @ pose[:3, :3].T)[0]) < np.radians(0.5)
    assert abs(scale - 1) < 0.01
    shrunk, scale = register_points(in_camera, 0.97 * in_base)
    assert abs(scale - 0.97) < 0.01  # a depth bias shows in the scale, not in the rotation
    np.testing.assert_allclose(shrunk[:3, :3], found[:3, :3], atol=1e-6)


def test_postures_lie_in_the_middle_of_the_learning_ranges() -> None:
    robot = load_robot("nicu")
    ranges = np.array([j.limits for j in robot.learn_joints])
    postures = placement_postures(robot, 50, seed=1)
    inset = 0.1 * (ranges[:, 1] - ranges[:, 0])
    assert (postures >= ranges[:, 0] + inset - 1e-12).all()
    assert (postures <= ranges[:, 1] - inset + 1e-12).all()
    np.testing.assert_array_equal(postures, placement_postures(robot, 50, seed=1))
