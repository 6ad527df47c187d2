"""Pictures of a :class:`~nicu_arm.simulator.world.PyBulletWorld`, rendered headless.

PyBullet's ``ER_TINY_RENDERER`` draws the scene without a display, from a :class:`CameraView`
(a target point in metres, world frame, seen from a distance, yaw and pitch; square pixels).
:func:`camera_image` returns the picture as an array; :func:`render_png` writes it as a PNG with
matplotlib. :func:`render_pose` and :func:`render_world` draw a robot for ``--render FILE.png``
(the zero pose before calibration, the reached pose after a reach, a virtual bus's world): angles
are URDF joint angles in radians by URDF joint name, points metres in the base frame.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pybullet as p
from matplotlib import image as mpl_image

from nicu_arm.robot_config import RobotConfig
from nicu_arm.simulator.world import PyBulletWorld

__all__ = ["CameraView", "camera_image", "render_png", "render_pose", "render_world"]

_NEAR_M = 0.01  # clipping planes of the camera, metres
_FAR_M = 10.0
_MARKER_HALF_SIZE = 0.008  # m: a 16 mm cube marks a target point


@dataclass(frozen=True)
class CameraView:
    """Where the camera is: it looks at ``target`` (m, world frame) from ``distance`` (m), turned
    by ``yaw`` and ``pitch`` (degrees, z up), with a vertical field of view ``fov`` (degrees)."""

    target: tuple[float, float, float] = (0.0, 0.0, 0.0)
    distance: float = 1.2
    yaw: float = 45.0
    pitch: float = -20.0
    fov: float = 60.0


def camera_image(
    world: PyBulletWorld, width: int = 640, height: int = 480, view: CameraView = CameraView()
) -> np.ndarray:
    """The scene as it is now, seen from ``view``: RGB, shape (height, width, 3), uint8."""
    if world.before_access is not None:
        world.before_access()
    cid = world.client_id
    view_matrix = p.computeViewMatrixFromYawPitchRoll(
        cameraTargetPosition=[float(v) for v in view.target],
        distance=view.distance,
        yaw=view.yaw,
        pitch=view.pitch,
        roll=0.0,
        upAxisIndex=2,
        physicsClientId=cid,
    )
    projection = p.computeProjectionMatrixFOV(
        fov=view.fov, aspect=width / height, nearVal=_NEAR_M, farVal=_FAR_M, physicsClientId=cid
    )
    pixels: Any = p.getCameraImage(
        width,
        height,
        viewMatrix=view_matrix,
        projectionMatrix=projection,
        renderer=p.ER_TINY_RENDERER,
        physicsClientId=cid,
    )[2]
    rgba = np.reshape(np.asarray(pixels, dtype=np.uint8), (height, width, 4))
    return np.ascontiguousarray(rgba[:, :, :3])


def render_png(
    world: PyBulletWorld,
    path: str | Path,
    width: int = 640,
    height: int = 480,
    view: CameraView = CameraView(),
) -> Path:
    """Render the scene (see :func:`camera_image`) to the PNG file ``path``; returns its path."""
    out = Path(path)
    mpl_image.imsave(out, camera_image(world, width, height, view), format="png")
    return out


def render_pose(
    robot: RobotConfig,
    angles: Mapping[str, float],
    path: str | Path,
    *,
    markers: Sequence[Sequence[float]] = (),
    width: int = 800,
    height: int = 600,
) -> Path:
    """Render ``robot`` with its joints at ``angles`` (and small cubes at ``markers``) to a PNG."""
    with PyBulletWorld(robot.urdf_path) as world:
        world.set_joint_angles(angles)
        for point in markers:
            world.add_obstacle(point, [_MARKER_HALF_SIZE] * 3)
        return render_world(world, path, width=width, height=height)


def render_world(
    world: PyBulletWorld, path: str | Path, *, width: int = 800, height: int = 600
) -> Path:
    """Render ``world`` as it is now to a PNG, from the robot's front right, 0.8 m away."""
    view = CameraView(target=(0.0, -0.08, 0.0), distance=0.8, yaw=50.0, pitch=-15.0)
    return render_png(world, path, width, height, view)
