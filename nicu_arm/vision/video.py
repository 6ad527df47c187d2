"""A real camera through OpenCV's ``cv2.VideoCapture``: a device index (``0``) or path
(``/dev/video0``), or anything else VideoCapture opens (a video file, a stream URL)."""

from __future__ import annotations

import cv2
import numpy as np

from nicu_arm.errors import CameraError
from nicu_arm.vision.detection import Regions

__all__ = ["VideoCamera"]


class VideoCamera:
    """Frames (RGB uint8) from ``device``, asked for at ``width`` x ``height`` pixels (the
    camera may refuse: the frames' own size is checked against what the intrinsics hold for)."""

    def __init__(self, device: str, width: int, height: int) -> None:
        source: int | str = int(device) if device.isdigit() else device
        self.device = device
        self._capture = cv2.VideoCapture(source)
        if not self._capture.isOpened():
            raise CameraError(
                f"cannot open the camera {device!r}",
                hint="give --camera as an index (0, 1, ...) or a device path (/dev/video0); "
                "`v4l2-ctl --list-devices` lists them on Linux",
            )
        self._capture.set(cv2.CAP_PROP_FRAME_WIDTH, width)
        self._capture.set(cv2.CAP_PROP_FRAME_HEIGHT, height)
        self.size = (width, height)

    def view(self) -> np.ndarray:
        """The next frame, RGB, (height, width, 3)."""
        ok, frame = self._capture.read()
        if not ok or frame is None:
            raise CameraError(f"the camera {self.device!r} gave no frame (unplugged?)")
        if (frame.shape[1], frame.shape[0]) != self.size:
            raise CameraError(
                f"the camera {self.device!r} gives {frame.shape[1]}x{frame.shape[0]} frames, "
                f"not the {self.size[0]}x{self.size[1]} its intrinsics are for"
            )
        return np.asarray(cv2.cvtColor(frame, cv2.COLOR_BGR2RGB))

    def capture(self) -> tuple[np.ndarray, Regions]:
        return self.view(), None

    def close(self) -> None:
        self._capture.release()
