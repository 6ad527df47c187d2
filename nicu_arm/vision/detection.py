"""Finding ArUco markers in an image and their poses in the camera's optical frame.

Detection is OpenCV's ``ArucoDetector`` with sub-pixel corner refinement; each marker's pose is
``solvePnP`` with ``SOLVEPNP_IPPE_SQUARE`` on its four corners. Camera frame: OpenCV's optical
frame (x right, y down, z along the line of sight), metres; images are RGB uint8 (H, W, 3) or
grey (H, W).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from nicu_arm.vision.markers import MarkerSpec, aruco_dictionary

__all__ = ["MarkerDetector", "MarkerPose", "Regions", "draw_detections"]

Regions = list[tuple[int, int, int, int]] | None
"""Where in an image to look: (x, y, width, height) pixel rectangles, or ``None``: everywhere."""


@dataclass(frozen=True)
class MarkerPose:
    """A marker seen in an image: its ``corners`` (4, 2) in pixels (top-left, top-right,
    bottom-right, bottom-left) and its frame in the camera's optical frame, ``pose`` (4, 4),
    metres; ``reprojection_px`` is the RMS distance of the corners from where the pose puts
    them."""

    marker_id: int
    corners: np.ndarray
    pose: np.ndarray
    reprojection_px: float

    @property
    def position(self) -> np.ndarray:
        """The marker's centre in the camera frame (3,), metres."""
        return self.pose[:3, 3]


class MarkerDetector:
    """Detects the markers of one dictionary and estimates their poses.

    ``camera_matrix`` (3, 3) and ``distortion`` (OpenCV's coefficients, or ``None`` for none)
    are the camera's intrinsics, in pixels.
    """

    def __init__(
        self,
        dictionary: str,
        camera_matrix: np.ndarray,
        distortion: np.ndarray | None = None,
    ) -> None:
        parameters = cv2.aruco.DetectorParameters()
        parameters.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_SUBPIX
        parameters.cornerRefinementWinSize = 3
        parameters.cornerRefinementMinAccuracy = 0.01
        parameters.cornerRefinementMaxIterations = 50
        self.dictionary = dictionary
        self._detector = cv2.aruco.ArucoDetector(aruco_dictionary(dictionary), parameters)
        self.camera_matrix = np.asarray(camera_matrix, dtype=float)
        self.distortion = np.zeros(5) if distortion is None else np.asarray(distortion, float)

    def detect(self, image: np.ndarray, regions: Regions = None) -> dict[int, np.ndarray]:
        """The markers found: corners (4, 2) in pixels of ``image`` by marker id (a marker seen
        twice: the first). ``regions`` (x, y, width, height) pixels: look only there (the rest
        of the image holds nothing); ``None``: the whole image."""
        height, width = image.shape[:2]
        found: dict[int, np.ndarray] = {}
        for x, y, w, h in regions if regions is not None else [(0, 0, width, height)]:
            crop = image[y : y + h, x : x + w]
            grey = crop if crop.ndim == 2 else cv2.cvtColor(crop, cv2.COLOR_RGB2GRAY)
            corners, ids, _ = self._detector.detectMarkers(grey)
            if ids is None:
                continue
            for marker_corners, marker_id in zip(corners, ids.reshape(-1), strict=True):
                where = np.asarray(marker_corners, float).reshape(4, 2) + np.array([x, y])
                found.setdefault(int(marker_id), where)
        return found

    def pose(self, marker: MarkerSpec, corners: np.ndarray) -> MarkerPose:
        """The pose of ``marker`` from its detected ``corners`` (4, 2) pixels."""
        object_points = marker.corners()
        image_points = np.asarray(corners, dtype=float).reshape(4, 1, 2)
        ok, rvec, tvec = cv2.solvePnP(
            object_points,
            image_points,
            self.camera_matrix,
            self.distortion,
            flags=cv2.SOLVEPNP_IPPE_SQUARE,
        )
        if not ok:
            raise ValueError(f"solvePnP found no pose for marker {marker.marker_id}")
        pose = np.eye(4)
        pose[:3, :3] = cv2.Rodrigues(rvec)[0]
        pose[:3, 3] = tvec.reshape(3)
        projected, _ = cv2.projectPoints(
            object_points, rvec, tvec, self.camera_matrix, self.distortion
        )
        error = float(np.sqrt(np.mean(np.sum((projected.reshape(4, 2) - corners) ** 2, axis=1))))
        return MarkerPose(marker.marker_id, np.asarray(corners, float), pose, error)

    def find(
        self, image: np.ndarray, marker: MarkerSpec, regions: Regions = None
    ) -> MarkerPose | None:
        """The pose of ``marker`` in ``image`` (in ``regions``, see :meth:`detect`), or
        ``None`` when it is not seen."""
        corners = self.detect(image, regions).get(marker.marker_id)
        return None if corners is None else self.pose(marker, corners)


def draw_detections(
    image: np.ndarray,
    poses: list[MarkerPose],
    detector: MarkerDetector,
    marker_sizes: dict[int, float],
) -> np.ndarray:
    """A copy of the RGB ``image`` with each marker's outline, id and axes drawn on it (axes:
    x red, y green, z blue, half the marker's size long)."""
    canvas = cv2.cvtColor(image, cv2.COLOR_RGB2BGR)  # OpenCV draws its colours in BGR
    if not poses:
        return image.copy()
    corners = [pose.corners.reshape(1, 4, 2).astype(np.float32) for pose in poses]
    ids = np.array([[pose.marker_id] for pose in poses], dtype=np.int32)
    cv2.aruco.drawDetectedMarkers(canvas, corners, ids)
    for pose in poses:
        rvec = cv2.Rodrigues(pose.pose[:3, :3])[0]
        cv2.drawFrameAxes(
            canvas,
            detector.camera_matrix,
            detector.distortion,
            rvec,
            pose.pose[:3, 3],
            marker_sizes[pose.marker_id] / 2,
        )
    return cv2.cvtColor(canvas, cv2.COLOR_BGR2RGB)
