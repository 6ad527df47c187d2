"""ArUco markers: which one, how big, its picture, and its corners in its own frame.

A marker's frame (OpenCV's): centre of the black square, x to the right of the printed picture,
y up it, z out of its face towards whoever looks at it; metres. ``size_m`` is the side of the
black square (the border bits included, the white margin around it not).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

__all__ = ["MarkerSpec", "aruco_dictionary", "known_dictionaries"]


def known_dictionaries() -> list[str]:
    """The names of OpenCV's predefined ArUco dictionaries (``DICT_4X4_50``, ...)."""
    return sorted(
        name for name in dir(cv2.aruco) if name.startswith("DICT_") and "APRILTAG" not in name
    )


def aruco_dictionary(name: str) -> cv2.aruco.Dictionary:
    """OpenCV's predefined dictionary ``name``; ``ValueError`` naming the known ones."""
    if name not in known_dictionaries():
        raise ValueError(
            f"unknown ArUco dictionary {name!r}; known: {', '.join(known_dictionaries())}"
        )
    return cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, name))


@dataclass(frozen=True)
class MarkerSpec:
    """Marker ``marker_id`` of the dictionary ``dictionary``, ``size_m`` metres across."""

    dictionary: str
    marker_id: int
    size_m: float

    def __post_init__(self) -> None:
        words = aruco_dictionary(self.dictionary).bytesList.shape[0]
        if not 0 <= self.marker_id < words:
            raise ValueError(
                f"marker id {self.marker_id} is not in {self.dictionary} (ids 0..{words - 1})"
            )
        if not self.size_m > 0:
            raise ValueError(f"marker size must be > 0 m, got {self.size_m}")

    @property
    def cells(self) -> int:
        """Cells across the black square: the dictionary's bits and a one-cell black border."""
        return int(aruco_dictionary(self.dictionary).markerSize) + 2

    @property
    def printed_side_m(self) -> float:
        """Side of the printed square with its white margin of one cell (metres)."""
        return self.size_m * (self.cells + 2) / self.cells

    def picture(self, cell_px: int = 16) -> np.ndarray:
        """The printed marker with its white margin: grey, uint8, square, ``cell_px`` per cell."""
        side = self.cells * cell_px
        marker = cv2.aruco.generateImageMarker(
            aruco_dictionary(self.dictionary), self.marker_id, side
        )
        return np.pad(marker, cell_px, constant_values=255)

    def write_picture(self, path: Path, cell_px: int = 16) -> Path:
        """Write :meth:`picture` as a PNG; returns ``path``."""
        rgb = cv2.cvtColor(self.picture(cell_px), cv2.COLOR_GRAY2BGR)
        if not cv2.imwrite(str(path), rgb):
            raise OSError(f"could not write the marker picture {path}")
        return path

    def corners(self) -> np.ndarray:
        """The black square's corners (4, 3) in the marker's frame, metres, in ArUco's order:
        top-left, top-right, bottom-right, bottom-left."""
        h = self.size_m / 2.0
        return np.array([[-h, h, 0.0], [h, h, 0.0], [h, -h, 0.0], [-h, -h, 0.0]])
