"""A simulated camera in a :class:`~nicu_arm.simulator.world.PyBulletWorld`, rendered headless.

A :class:`SimulatedCamera` sits on a URDF link whose frame is the camera's optical frame in
OpenCV's convention: x to the right of the image, y down, z along the line of sight (metres).
It renders with PyBullet's ``ER_TINY_RENDERER`` (no display needed) through a pinhole of
:class:`CameraIntrinsics`: square pixels, focal length from the vertical field of view,
``fy = height / (2 tan(fov / 2))``, principal point at the image centre ``((W-1)/2, (H-1)/2)``
(pixel centres at whole numbers), no lens distortion. Pixel noise and blur
(:class:`ImageDegradation`) are added to each frame.

A :class:`TexturedQuad` is a flat square with a picture on it (a printed marker) that a link
carries at a fixed pose: a visual body without mass or collision shape, moved to its link before
every frame, so it changes nothing in the physics. It is a textured OBJ quad
(``urdf/meshes/marker_quad.obj``): PyBullet maps a texture onto a primitive box badly.

PyBullet's view matrix is OpenGL's camera frame (x right, y up, z backwards): y and z flipped
against the optical frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from hal.quiet_output import quiet_output
from nicu_arm.simulator.world import PyBulletWorld
from urdf import URDF_DIR

with quiet_output():  # its build banner
    import pybullet as p

__all__ = [
    "QUAD_MESH",
    "CameraIntrinsics",
    "ImageDegradation",
    "SimulatedCamera",
    "TexturedQuad",
]

QUAD_MESH = URDF_DIR / "meshes" / "marker_quad.obj"
"""A unit square in its xy plane facing +z, texture coordinates 0..1 across it."""

_OPTICAL_TO_GL = np.diag([1.0, -1.0, -1.0, 1.0])

BACKGROUND_RGB = (255, 255, 255)
"""The colour TinyRenderer leaves where no surface is (and the frame outside rendered windows)."""


@dataclass(frozen=True)
class CameraIntrinsics:
    """A pinhole camera: ``width`` x ``height`` pixels, vertical field of view in degrees."""

    width: int
    height: int
    vertical_fov_deg: float

    def __post_init__(self) -> None:
        if self.width < 1 or self.height < 1:
            raise ValueError(f"image size must be positive, got {self.width}x{self.height}")
        if not 0 < self.vertical_fov_deg < 180:
            raise ValueError(
                f"vertical field of view must be in (0, 180) degrees, got {self.vertical_fov_deg}"
            )

    @property
    def focal_px(self) -> float:
        """Focal length in pixels (the same along x and y: square pixels)."""
        return self.height / (2.0 * math.tan(math.radians(self.vertical_fov_deg) / 2.0))

    def matrix(self) -> np.ndarray:
        """The camera matrix K (3, 3), pixels: ``[[f, 0, cx], [0, f, cy], [0, 0, 1]]``."""
        f = self.focal_px
        return np.array(
            [[f, 0.0, (self.width - 1) / 2.0], [0.0, f, (self.height - 1) / 2.0], [0.0, 0.0, 1.0]]
        )


@dataclass(frozen=True)
class ImageDegradation:
    """What a real camera adds: Gaussian pixel noise of ``noise_std`` grey levels (0-255) and a
    Gaussian blur of ``blur_sigma_px`` pixels; ``seed`` makes the noise repeatable."""

    noise_std: float = 0.0
    blur_sigma_px: float = 0.0
    seed: int = 0

    def __post_init__(self) -> None:
        if self.noise_std < 0 or self.blur_sigma_px < 0:
            raise ValueError("pixel noise and blur must be >= 0")


class TexturedQuad:
    """A square picture of side ``side_m`` metres carried by ``link`` of the world's robot.

    ``mount`` (4, 4) is the square's frame in the link's frame: its centre, its face towards +z,
    the picture's top edge towards +y and its right edge towards +x. ``texture`` is an image file
    (PNG) PyBullet can load.
    """

    def __init__(
        self, world: PyBulletWorld, link: str, mount: np.ndarray, side_m: float, texture: Path
    ) -> None:
        if side_m <= 0:
            raise ValueError(f"the square's side must be > 0 m, got {side_m}")
        self.world = world
        self.link = link
        self.mount = np.asarray(mount, dtype=float)
        self.side_m = side_m
        world.link_pose(link)  # fails early on an unknown link
        cid = world.client_id
        visual = p.createVisualShape(
            p.GEOM_MESH,
            fileName=str(QUAD_MESH),
            meshScale=[side_m, side_m, side_m],
            physicsClientId=cid,
        )
        self.body_id: int = p.createMultiBody(
            baseMass=0.0,
            baseCollisionShapeIndex=-1,
            baseVisualShapeIndex=visual,
            physicsClientId=cid,
        )
        texture_id = p.loadTexture(str(texture), physicsClientId=cid)
        if texture_id < 0:
            raise ValueError(f"PyBullet could not load the texture {texture}")
        p.changeVisualShape(
            self.body_id,
            -1,
            textureUniqueId=texture_id,
            rgbaColor=[1, 1, 1, 1],
            physicsClientId=cid,
        )
        self.follow()

    def pose(self) -> np.ndarray:
        """The square's frame in the world (4, 4), metres: where its link carries it now."""
        pose: np.ndarray = self.world.link_pose(self.link) @ self.mount
        return pose

    def follow(self) -> None:
        """Move the square to where its link carries it."""
        pose = self.pose()
        quaternion = _quaternion(pose[:3, :3])
        p.resetBasePositionAndOrientation(
            self.body_id, pose[:3, 3].tolist(), quaternion, physicsClientId=self.world.client_id
        )


def _quaternion(rotation: np.ndarray) -> list[float]:
    """PyBullet's (x, y, z, w) quaternion of a rotation matrix."""
    m = rotation
    w = math.sqrt(max(0.0, 1.0 + m[0, 0] + m[1, 1] + m[2, 2])) / 2.0
    x = math.sqrt(max(0.0, 1.0 + m[0, 0] - m[1, 1] - m[2, 2])) / 2.0
    y = math.sqrt(max(0.0, 1.0 - m[0, 0] + m[1, 1] - m[2, 2])) / 2.0
    z = math.sqrt(max(0.0, 1.0 - m[0, 0] - m[1, 1] + m[2, 2])) / 2.0
    x = math.copysign(x, m[2, 1] - m[1, 2])
    y = math.copysign(y, m[0, 2] - m[2, 0])
    z = math.copysign(z, m[1, 0] - m[0, 1])
    return [x, y, z, w]


class SimulatedCamera:
    """A camera on ``link`` of the world's robot (its optical frame; see the module docstring).

    The camera looks out of the link that carries its frame (NICU's head): that link is hidden
    from the renderer, whose triangles behind the image plane would otherwise smear the view.

    :meth:`capture` renders the whole frame. :meth:`capture_markers` renders only windows around
    the quads this camera knows (each one's projected outline with a margin; the frame outside
    them is left at the background colour): the same pixels as :meth:`capture` inside the
    windows, at a fraction of the cost, for a detector that looks only for markers. Quads move
    to their links before every frame. ``near_m`` and ``far_m`` are the clipping distances along
    the line of sight.
    """

    def __init__(
        self,
        world: PyBulletWorld,
        link: str,
        intrinsics: CameraIntrinsics,
        degradation: ImageDegradation = ImageDegradation(),
        *,
        near_m: float = 0.02,
        far_m: float = 5.0,
    ) -> None:
        self.world = world
        self.link = link
        self.intrinsics = intrinsics
        self.degradation = degradation
        self.near_m = near_m
        self.far_m = far_m
        self.quads: list[TexturedQuad] = []
        self._rng = np.random.default_rng(degradation.seed)
        shape = (intrinsics.height, intrinsics.width, 3)
        self._canvas = np.full(shape, BACKGROUND_RGB, dtype=np.uint8)  # reused frame to frame
        self._drawn: list[_Window] = []
        world.hide_link(world.parent_link(link))

    def add_quad(self, link: str, mount: np.ndarray, side_m: float, texture: Path) -> TexturedQuad:
        """Put a :class:`TexturedQuad` on ``link`` (see there); it follows its link in every
        frame this camera takes."""
        quad = TexturedQuad(self.world, link, mount, side_m, texture)
        self.quads.append(quad)
        return quad

    def pose(self) -> np.ndarray:
        """The camera's optical frame in the world (4, 4), metres."""
        return self.world.link_pose(self.link)

    def capture(self) -> np.ndarray:
        """The whole view now: RGB, shape (height, width, 3), uint8, with noise and blur."""
        for quad in self.quads:
            quad.follow()
        size = self.intrinsics
        window = _Window(0, 0, size.width, size.height)
        return self._degrade(self._render(window, self.pose()))

    def capture_markers(
        self, margin: float = 0.1, margin_px: int = 6
    ) -> tuple[np.ndarray, list[tuple[int, int, int, int]]]:
        """The view now, rendered only in windows around the quads in view: each quad's
        projected outline grown by ``margin`` of its size and ``margin_px`` pixels on every side.
        Returns the frame (RGB, (height, width, 3), uint8; background colour outside the
        windows) and the windows as (x, y, width, height) in pixels."""
        canvas = self._canvas
        for window in self._drawn:  # back to background where the last frame drew
            canvas[window.slices()] = BACKGROUND_RGB
        pose = self.pose()
        for quad in self.quads:
            quad.follow()
        self._drawn = [
            window
            for window in (self._window(quad, pose, margin, margin_px) for quad in self.quads)
            if window is not None
        ]
        for window in self._drawn:
            canvas[window.slices()] = self._degrade(self._render(window, pose))
        return canvas.copy(), [(w.x, w.y, w.width, w.height) for w in self._drawn]

    def _window(
        self, quad: TexturedQuad, pose: np.ndarray, margin: float, margin_px: int
    ) -> _Window | None:
        """The pixel window around ``quad`` in the frame, or ``None`` if it is not in view."""
        half = quad.side_m / 2.0
        square = np.array([[-half, -half], [half, -half], [half, half], [-half, half]])
        local = np.column_stack([square, np.zeros(4), np.ones(4)])
        in_camera = (np.linalg.inv(pose) @ quad.pose() @ local.T)[:3]
        if np.any(in_camera[2] <= self.near_m):
            return None
        pixels = self.intrinsics.matrix() @ (in_camera / in_camera[2])
        low, high = pixels[:2].min(axis=1), pixels[:2].max(axis=1)
        grow = margin * (high - low) + margin_px
        size = self.intrinsics
        x0, y0 = np.floor(np.maximum(low - grow, 0)).astype(int)
        x1, y1 = np.ceil(np.minimum(high + grow, [size.width - 1, size.height - 1])).astype(int)
        if x1 <= x0 or y1 <= y0:
            return None
        return _Window(int(x0), int(y0), int(x1 - x0 + 1), int(y1 - y0 + 1))

    def _render(self, window: _Window, pose: np.ndarray) -> np.ndarray:
        view = _OPTICAL_TO_GL @ np.linalg.inv(pose)
        pixels: Any = p.getCameraImage(
            window.width,
            window.height,
            viewMatrix=view.T.reshape(-1).tolist(),  # column-major
            projectionMatrix=self._projection(window),
            renderer=p.ER_TINY_RENDERER,
            flags=p.ER_NO_SEGMENTATION_MASK,
            physicsClientId=self.world.client_id,
        )[2]
        rgba = np.reshape(np.asarray(pixels, dtype=np.uint8), (window.height, window.width, 4))
        return np.ascontiguousarray(rgba[:, :, :3])

    def _projection(self, window: _Window) -> list[float]:
        """OpenGL's projection (column-major) of the pixel window of the full frame: the full
        frame's pinhole, its principal point moved to the window's place."""
        size = self.intrinsics
        f = size.focal_px
        near, far = self.near_m, self.far_m
        matrix = np.zeros((4, 4))
        matrix[0, 0] = 2.0 * f / window.width
        matrix[0, 2] = 1.0 - (size.width - 2.0 * window.x) / window.width
        matrix[1, 1] = 2.0 * f / window.height
        matrix[1, 2] = (size.height - 2.0 * window.y) / window.height - 1.0
        matrix[2, 2] = -(far + near) / (far - near)
        matrix[2, 3] = -2.0 * far * near / (far - near)
        matrix[3, 2] = -1.0
        return matrix.T.reshape(-1).tolist()

    def _degrade(self, image: np.ndarray) -> np.ndarray:
        degradation = self.degradation
        if degradation.blur_sigma_px > 0:
            image = cv2.GaussianBlur(image, (0, 0), degradation.blur_sigma_px)
        if degradation.noise_std > 0:
            noise = self._rng.standard_normal(image.shape, dtype=np.float32)
            noisy = image + np.float32(degradation.noise_std) * noise
            image = np.clip(noisy, 0, 255, out=noisy).astype(np.uint8)
        return image


@dataclass(frozen=True)
class _Window:
    """A rectangle of the frame: top-left pixel (``x``, ``y``) and size, pixels."""

    x: int
    y: int
    width: int
    height: int

    def slices(self) -> tuple[slice, slice]:
        """Row and column slices of the window in the frame."""
        return slice(self.y, self.y + self.height), slice(self.x, self.x + self.width)
