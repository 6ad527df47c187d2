"""nicu_arm.simulator.pictures: headless pictures of a PyBullet world."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib import image as mpl_image

from nicu_arm.simulator.pictures import CameraView, camera_image, render_png
from nicu_arm.simulator.world import PyBulletWorld
from urdf import URDF_DIR


def test_camera_image_is_rgb_and_the_png_holds_the_same_pixels(tmp_path: Path) -> None:
    with PyBulletWorld(URDF_DIR / "nicu.urdf") as world:
        view = CameraView(target=(0.0, -0.08, 0.0), distance=0.8)
        rgb = camera_image(world, 40, 30, view)
        out = render_png(world, tmp_path / "nicu.png", 40, 30, view)
    assert rgb.shape == (30, 40, 3) and rgb.dtype == np.uint8
    assert len(np.unique(rgb.reshape(-1, 3), axis=0)) > 1  # the arm, not a blank frame
    saved = mpl_image.imread(out)
    assert saved.shape[:2] == (30, 40)
    assert np.array_equal(np.round(saved[:, :, :3] * 255).astype(np.uint8), rgb)
