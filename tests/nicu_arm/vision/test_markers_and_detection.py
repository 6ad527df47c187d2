"""ArUco markers: the picture decodes to its id, corners in ArUco's order, a pose from IPPE."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from nicu_arm.vision.detection import MarkerDetector, draw_detections
from nicu_arm.vision.markers import MarkerSpec

K = np.array([[500.0, 0.0, 319.5], [0.0, 500.0, 239.5], [0.0, 0.0, 1.0]])


def _seen(spec: MarkerSpec, pose: np.ndarray) -> np.ndarray:
    """The marker's picture warped into a 640 x 480 image as a pinhole at ``pose`` sees it."""
    picture = spec.picture(cell_px=20)
    side = picture.shape[0]
    half = spec.printed_side_m / 2
    printed = np.array([[-half, half, 0], [half, half, 0], [half, -half, 0], [-half, -half, 0]])
    projected, _ = cv2.projectPoints(
        printed, cv2.Rodrigues(pose[:3, :3])[0], pose[:3, 3], K, np.zeros(5)
    )
    source = np.float32([[0, 0], [side, 0], [side, side], [0, side]]) - 0.5
    warp = cv2.getPerspectiveTransform(source, projected.reshape(4, 2).astype(np.float32))
    image = cv2.warpPerspective(picture, warp, (640, 480), borderValue=255, flags=cv2.INTER_AREA)
    return cv2.cvtColor(image, cv2.COLOR_GRAY2RGB)


def test_the_picture_decodes_to_its_id_and_the_pose_comes_back() -> None:
    spec = MarkerSpec("DICT_4X4_50", 7, 0.05)
    pose = np.eye(4)
    tilt = cv2.Rodrigues(np.array([0.5, -0.3, 0.2]))[0]
    pose[:3, :3] = tilt @ np.diag([1.0, -1.0, -1.0])  # facing the camera, tilted
    pose[:3, 3] = [0.02, -0.01, 0.35]
    image = _seen(spec, pose)
    detector = MarkerDetector("DICT_4X4_50", K)
    assert set(detector.detect(image)) == {7}
    found = detector.find(image, spec)
    assert found is not None
    assert np.linalg.norm(found.position - pose[:3, 3]) < 0.003
    assert found.reprojection_px < 0.5
    angle = np.linalg.norm(cv2.Rodrigues(found.pose[:3, :3] @ pose[:3, :3].T)[0])
    assert angle < np.radians(3)
    assert detector.find(image, MarkerSpec("DICT_4X4_50", 8, 0.05)) is None
    drawn = draw_detections(image, [found], detector, {7: 0.05})
    assert drawn.shape == image.shape and (drawn != image).any()


def test_corners_are_in_arucos_order() -> None:
    corners = MarkerSpec("DICT_4X4_50", 0, 0.04).corners()
    np.testing.assert_allclose(corners[0], [-0.02, 0.02, 0])  # top-left
    np.testing.assert_allclose(corners[2], [0.02, -0.02, 0])  # bottom-right


def test_a_marker_outside_its_dictionary_is_refused() -> None:
    with pytest.raises(ValueError, match=r"ids 0\.\.49"):
        MarkerSpec("DICT_4X4_50", 50, 0.05)
    with pytest.raises(ValueError, match="unknown ArUco dictionary"):
        MarkerSpec("DICT_9X9_1", 0, 0.05)
