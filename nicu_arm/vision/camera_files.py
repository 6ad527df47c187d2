"""Camera files beside the joint calibration: the camera's intrinsics and its place on the robot.

``ROBOT-BACKEND-intrinsics.yaml`` (``calibrate-camera --intrinsics``): the camera matrix and
distortion coefficients (OpenCV's model, pixels) of a ``width`` x ``height`` image.
``ROBOT-BACKEND-camera.yaml`` (``calibrate-camera``): the camera's optical frame in the robot's
base frame (``pose``: a 4 x 4 transform, metres; optical frame x right, y down, z along the line
of sight), the registration's residual (mm), and the device and intrinsics it was measured with.
Both are YAML, written atomically.
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import TypeVar

import numpy as np
import yaml

from hal.errors import ConfigError
from hal.yaml_documents import load_document
from nicu_arm.atomic import atomic_write_text
from nicu_arm.errors import CameraError
from nicu_arm.paths import calibration_path

__all__ = [
    "CameraIntrinsicsFile",
    "CameraPlacement",
    "camera_path",
    "intrinsics_path",
    "load_intrinsics",
    "load_placement",
]


def intrinsics_path(robot: str, backend: str) -> Path:
    """Default intrinsics file of a robot's camera on a backend, beside its joint calibration."""
    joints = calibration_path(robot, backend)
    return joints.with_name(f"{joints.stem}-intrinsics.yaml")


def camera_path(robot: str, backend: str) -> Path:
    """Default file of a robot's camera placement on a backend, beside its joint calibration."""
    joints = calibration_path(robot, backend)
    return joints.with_name(f"{joints.stem}-camera.yaml")


@dataclass(frozen=True)
class CameraIntrinsicsFile:
    """A camera's intrinsics: ``camera_matrix`` (3 x 3, pixels), ``distortion`` (OpenCV's
    coefficients), the image size they hold for, and the calibration's RMS reprojection error
    (pixels) over ``frames`` board views."""

    device: str
    width: int
    height: int
    camera_matrix: list[list[float]]
    distortion: list[float]
    rms_px: float
    frames: int
    created: str = ""

    def matrix(self) -> np.ndarray:
        return np.array(self.camera_matrix, dtype=float)

    def save(self, path: Path) -> None:
        _save(path, "camera intrinsics (nicu-arm calibrate-camera --intrinsics)", self)


@dataclass(frozen=True)
class CameraPlacement:
    """Where the camera is on the robot: ``pose`` (4 x 4, base frame -> optical frame, metres),
    from ``postures`` registered marker positions with an RMS ``residual_mm``."""

    robot: str
    backend: str
    device: str
    pose: list[list[float]]
    residual_mm: float
    postures: int
    intrinsics: CameraIntrinsicsFile
    created: str = ""

    def matrix(self) -> np.ndarray:
        return np.array(self.pose, dtype=float)

    def save(self, path: Path) -> None:
        _save(path, "camera placement (nicu-arm calibrate-camera)", self)


def _save(path: Path, title: str, document: CameraIntrinsicsFile | CameraPlacement) -> None:
    from dataclasses import asdict, replace

    stamped = replace(document, created=datetime.now(UTC).isoformat(timespec="seconds"))
    path.parent.mkdir(parents=True, exist_ok=True)
    text = f"# {title}\n" + yaml.safe_dump(asdict(stamped), sort_keys=False)
    atomic_write_text(path, text)


def load_intrinsics(path: Path) -> CameraIntrinsicsFile:
    """The intrinsics in ``path``; a :class:`CameraError` saying what to run if it is missing."""
    return _load(
        CameraIntrinsicsFile,
        path,
        "camera intrinsics",
        "run `nicu-arm calibrate-camera --intrinsics` with a ChArUco board in view",
    )


def load_placement(path: Path) -> CameraPlacement:
    """The camera placement in ``path``; a :class:`CameraError` saying what to run if missing."""
    return _load(
        CameraPlacement,
        path,
        "camera placement",
        "run `nicu-arm calibrate-camera --robot R --port DEV --camera CAM` first",
    )


_Document = TypeVar("_Document")


def _load(kind: type[_Document], path: Path, what: str, missing_hint: str) -> _Document:
    """The ``kind`` document in ``path``; :class:`CameraError` if it is missing (with the hint)
    or does not read."""
    if not path.is_file():
        raise CameraError(f"no {what} at {path}", hint=missing_hint)
    try:
        return load_document(kind, path)
    except ConfigError as error:
        raise CameraError(f"{path}: {error}") from None
