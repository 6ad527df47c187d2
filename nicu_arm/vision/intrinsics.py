"""Calibrating a camera's intrinsics from views of a ChArUco board (OpenCV).

The board (:data:`BOARD`): 6 x 6 chessboard squares of 25 mm with 18 mm ArUco markers of
``DICT_5X5_100`` in the white squares (ids 0..17), printed square with a margin; 25 inner
corners. Each view is searched with OpenCV's ``CharucoDetector.detectBoard``; the corners found
are matched to the board's points (``CharucoBoard.matchImagePoints``), and ``cv2.calibrateCamera``
fits the camera matrix (pixels) and the distortion coefficients over all views with at least
:data:`MIN_CORNERS` corners. The views should show the board at different distances and tilts.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, cast

import cv2
import numpy as np

from nicu_arm.errors import CameraError

__all__ = ["BOARD", "MIN_CORNERS", "BoardSpec", "IntrinsicsFit", "board_corners", "fit_intrinsics"]

MIN_CORNERS = 8
"""Fewest board corners a view must show to be used."""


@dataclass(frozen=True)
class BoardSpec:
    """A ChArUco board: ``squares`` across and down, square and marker sides in metres."""

    squares: int = 6
    square_m: float = 0.025
    marker_m: float = 0.018
    dictionary: str = "DICT_5X5_100"

    def board(self) -> cv2.aruco.CharucoBoard:
        return cv2.aruco.CharucoBoard(
            (self.squares, self.squares),
            self.square_m,
            self.marker_m,
            cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, self.dictionary)),
        )

    @property
    def printed_side_m(self) -> float:
        """Side of the printed picture: the squares and a margin of half a square each side."""
        return (self.squares + 1) * self.square_m

    def picture(self, square_px: int = 40) -> np.ndarray:
        """The printed board with its white margin: grey, uint8, square."""
        side = (self.squares + 1) * square_px
        return np.asarray(
            self.board().generateImage((side, side), marginSize=square_px // 2, borderBits=1)
        )


BOARD = BoardSpec()


@dataclass(frozen=True)
class IntrinsicsFit:
    """A calibration: camera matrix (3, 3) pixels, distortion coefficients, RMS reprojection
    error (pixels), and how many views were used of how many offered."""

    camera_matrix: np.ndarray
    distortion: np.ndarray
    rms_px: float
    views: int
    offered: int


def board_corners(
    image: np.ndarray, board: BoardSpec = BOARD
) -> tuple[np.ndarray, np.ndarray] | None:
    """The board's points (N, 3) metres and their image points (N, 2) pixels in an RGB or grey
    image, or ``None`` when fewer than :data:`MIN_CORNERS` corners are found."""
    grey = image if image.ndim == 2 else cv2.cvtColor(image, cv2.COLOR_RGB2GRAY)
    charuco = board.board()
    corners, ids, _, _ = cv2.aruco.CharucoDetector(charuco).detectBoard(grey)
    if corners is None or ids is None or len(corners) < MIN_CORNERS:
        return None
    # the stubs want marker corners (a sequence); ChArUco corners are one (N, 1, 2) array
    object_points, image_points = charuco.matchImagePoints(cast(Any, corners), ids)
    return np.asarray(object_points).reshape(-1, 3), np.asarray(image_points).reshape(-1, 2)


def fit_intrinsics(
    images: list[np.ndarray], board: BoardSpec = BOARD, min_views: int = 5
) -> IntrinsicsFit:
    """Calibrate from ``images`` (all the same size) of ``board``; a :class:`CameraError` when
    fewer than ``min_views`` show enough of it."""
    if not images:
        raise CameraError("no images to calibrate the camera from")
    height, width = images[0].shape[:2]
    object_points, image_points = [], []
    for image in images:
        found = board_corners(image, board)
        if found is not None:
            object_points.append(found[0].astype(np.float32))
            image_points.append(found[1].astype(np.float32))
    if len(object_points) < min_views:
        raise CameraError(
            f"the ChArUco board was found in {len(object_points)} of {len(images)} views, "
            f"fewer than {min_views}",
            hint="show the whole board (6 x 6 squares of 25 mm, DICT_5X5_100) at several "
            "distances and tilts",
        )
    rms, matrix, distortion, _, _ = cv2.calibrateCamera(
        object_points, image_points, (width, height), None, None
    )
    return IntrinsicsFit(
        np.asarray(matrix),
        np.asarray(distortion).reshape(-1),
        float(rms),
        len(object_points),
        len(images),
    )
