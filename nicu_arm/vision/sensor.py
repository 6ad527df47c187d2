"""The camera hand sensor: the hand's marker seen by a camera, expressed in the base frame.

Each measurement takes a frame, finds the hand's marker (:mod:`nicu_arm.vision.detection`) and
chains three transforms: base frame -> camera optical frame (the camera's pose: from the URDF on
the simulator, from ``nicu-arm calibrate-camera`` on a real robot), camera -> marker (the
detected pose), marker -> hand link (the inverse of the marker's mount in the robot config).
The result is the hand link's origin in metres, base frame. A frame in which the marker is not
found raises :class:`~nicu_arm.errors.MarkerNotSeenError`: the learner skips and counts it.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Protocol

import cv2
import numpy as np

from nicu_arm.camera_config import MarkerConfig
from nicu_arm.errors import MarkerNotSeenError
from nicu_arm.kinematics import rpy_matrix
from nicu_arm.vision.detection import MarkerDetector, MarkerPose, Regions, draw_detections
from nicu_arm.vision.markers import MarkerSpec

__all__ = ["CameraHandSensor", "FrameSource", "marker_mount", "marker_spec", "save_picture"]


class FrameSource(Protocol):
    """Where images come from (RGB uint8, (H, W, 3))."""

    def capture(self) -> tuple[np.ndarray, Regions]:
        """A frame for detection and where in it to look (``None``: everywhere; the simulator
        renders only around its markers)."""
        ...

    def view(self) -> np.ndarray:
        """A whole frame, for a picture."""
        ...


def marker_spec(config: MarkerConfig) -> MarkerSpec:
    """The :class:`MarkerSpec` of a robot config's marker."""
    return MarkerSpec(config.dictionary, config.marker_id, config.size_m)


def marker_mount(config: MarkerConfig) -> np.ndarray:
    """The marker's frame in the hand link's frame, (4, 4), metres."""
    mount = np.eye(4)
    mount[:3, :3] = rpy_matrix(*config.rpy)
    mount[:3, 3] = config.xyz
    return mount


class CameraHandSensor:
    """Senses the hand through ``marker`` (carried at ``mount``, hand link frame) in the frames
    of ``source``; ``camera_pose`` (4, 4) is the camera's optical frame in the base frame.

    ``unseen`` counts the frames in which the marker was not found; :attr:`last` is the latest
    frame and the marker poses found in it. ``release`` is called by :meth:`close`.
    """

    def __init__(
        self,
        source: FrameSource,
        detector: MarkerDetector,
        marker: MarkerSpec,
        mount: np.ndarray,
        camera_pose: np.ndarray,
        release: Callable[[], None] | None = None,
    ) -> None:
        self.source = source
        self._release = release
        self.detector = detector
        self.marker = marker
        self.camera_pose = np.asarray(camera_pose, dtype=float)
        self._hand_in_marker = np.linalg.inv(np.asarray(mount, dtype=float))
        self.unseen = 0
        self.last: tuple[np.ndarray, list[MarkerPose]] | None = None

    def hand_position(self, joints: np.ndarray) -> np.ndarray:
        """The hand link's origin (3,), metres, base frame; the joints are not used."""
        image, regions = self.source.capture()
        seen = self.detector.find(image, self.marker, regions)
        self.last = (image, [] if seen is None else [seen])
        if seen is None:
            self.unseen += 1
            raise MarkerNotSeenError(
                f"marker {self.marker.marker_id} ({self.marker.dictionary}) not found in the "
                "camera's image (out of view, occluded or blurred)"
            )
        return (self.camera_pose @ seen.pose @ self._hand_in_marker)[:3, 3].copy()

    def marker_pose(self, marker: MarkerSpec) -> np.ndarray:
        """Another ``marker`` in view: its frame in the base frame (4, 4), metres (its centre
        and, in the third column, the normal out of its face); :class:`MarkerNotSeenError`
        when it is not found."""
        image, regions = self.source.capture()
        seen = self.detector.find(image, marker, regions)
        self.last = (image, [] if seen is None else [seen])
        if seen is None:
            raise MarkerNotSeenError(
                f"marker {marker.marker_id} ({marker.dictionary}) not found in the camera's image"
            )
        return self.camera_pose @ seen.pose

    def close(self) -> None:
        """Release the camera if this sensor owns it (a real one; the simulator's closes with
        the simulator)."""
        if self._release is not None:
            self._release()
            self._release = None

    def picture(self, markers: list[MarkerSpec]) -> np.ndarray:
        """A whole frame now, with ``markers`` (those found) outlined and their axes drawn."""
        image = self.source.view()
        found = self.detector.detect(image)
        poses = [
            self.detector.pose(marker, found[marker.marker_id])
            for marker in markers
            if marker.marker_id in found
        ]
        sizes = {marker.marker_id: marker.size_m for marker in markers}
        return draw_detections(image, poses, self.detector, sizes)


def save_picture(image: np.ndarray, path: Path) -> Path:
    """Write an RGB ``image`` to the PNG (or any OpenCV format) ``path``; returns ``path``."""
    if not cv2.imwrite(str(path), cv2.cvtColor(image, cv2.COLOR_RGB2BGR)):
        raise OSError(f"could not write the picture {path}")
    return path
