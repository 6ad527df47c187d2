"""The ``camera:`` section of a robot config: where the camera is, its image, the hand's marker.

A robot gets a camera through its config, not code: ``link`` names the URDF link whose frame is
the camera's optical frame (OpenCV's: x right, y down, z along the line of sight), the image
settings say what the simulator renders (``width`` x ``height`` pixels, vertical field of view in
degrees, pixel noise in grey levels 0-255, blur in pixels), and ``marker`` which ArUco marker
the hand carries and where: its frame in the hand link's frame (``xyz`` metres, ``rpy`` URDF
roll-pitch-yaw radians; the marker's z out of its face, x to the right of the picture, y up it).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from hal.errors import ConfigError

__all__ = ["CameraConfig", "MarkerConfig", "check_camera"]


@dataclass(frozen=True)
class MarkerConfig:
    """The marker on the hand: ``dictionary`` (OpenCV's name, e.g. ``DICT_4X4_50``), its id,
    ``size_m`` (side of the black square, metres), and its frame in the hand link's frame."""

    dictionary: str
    marker_id: int = field(metadata={"yaml": "id"})
    size_m: float
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float]


@dataclass(frozen=True)
class CameraConfig:
    """A camera on ``link``; image settings with defaults (see the module docstring)."""

    link: str
    marker: MarkerConfig
    width: int = 1280
    height: int = 960
    vertical_fov_deg: float = 80.0
    noise_std: float = 2.0
    blur_sigma_px: float = 0.5


def check_camera(camera: CameraConfig, path: str) -> CameraConfig:
    """``camera`` if its values make sense; a :class:`ConfigError` naming the field if not."""
    if camera.width < 16 or camera.height < 16:
        raise ConfigError(
            path,
            "camera.width",
            f"expected at least 16 x 16 pixels, got {camera.width} x {camera.height}",
        )
    if not 1.0 <= camera.vertical_fov_deg <= 170.0:
        raise ConfigError(
            path,
            "camera.vertical_fov_deg",
            f"expected 1..170 degrees, got {camera.vertical_fov_deg}",
        )
    if camera.noise_std < 0 or camera.blur_sigma_px < 0:
        raise ConfigError(path, "camera.noise_std", "pixel noise and blur must be >= 0")
    if not camera.marker.size_m > 0:
        raise ConfigError(
            path, "camera.marker.size_m", f"expected > 0 m, got {camera.marker.size_m}"
        )
    if camera.marker.marker_id < 0:
        raise ConfigError(path, "camera.marker.id", f"expected >= 0, got {camera.marker.marker_id}")
    return camera
