"""A real camera through cv2.VideoCapture, here fed by a video file."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

from nicu_arm.errors import CameraError
from nicu_arm.vision.detection import MarkerDetector
from nicu_arm.vision.markers import MarkerSpec
from nicu_arm.vision.video import VideoCamera


def _video(path: Path, frames: int = 3) -> Path:
    spec = MarkerSpec("DICT_4X4_50", 7, 0.05)
    frame = np.full((480, 640, 3), 255, np.uint8)
    frame[140:340, 220:420] = cv2.cvtColor(
        cv2.resize(spec.picture(), (200, 200)), cv2.COLOR_GRAY2BGR
    )
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter.fourcc(*"MJPG"), 10, (640, 480))
    for _ in range(frames):
        writer.write(frame)
    writer.release()
    return path


def test_frames_come_as_rgb_of_the_asked_size_and_run_out_clearly(tmp_path: Path) -> None:
    camera = VideoCamera(str(_video(tmp_path / "hand.avi")), 640, 480)
    try:
        image, regions = camera.capture()
        assert image.shape == (480, 640, 3) and regions is None
        k = np.array([[500.0, 0, 319.5], [0, 500.0, 239.5], [0, 0, 1]])
        assert set(MarkerDetector("DICT_4X4_50", k).detect(image)) == {7}
        camera.view()
        camera.view()
        with pytest.raises(CameraError, match="gave no frame"):
            camera.view()
    finally:
        camera.close()


def test_a_frame_of_another_size_than_the_intrinsics_is_refused(tmp_path: Path) -> None:
    camera = VideoCamera(str(_video(tmp_path / "hand.avi")), 1280, 960)
    try:
        with pytest.raises(CameraError, match="not the 1280x960"):
            camera.view()
    finally:
        camera.close()


def test_a_camera_that_is_not_there_says_how_to_name_one(tmp_path: Path) -> None:
    with pytest.raises(CameraError, match="cannot open the camera") as caught:
        VideoCamera(str(tmp_path / "no-such-video.avi"), 640, 480)
    assert caught.value.hint is not None and "/dev/video0" in caught.value.hint
