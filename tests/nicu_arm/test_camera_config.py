"""A robot's camera comes from its config: the camera: section, checked field by field."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from firmware_config import ROBOTS_DIR
from hal.errors import ConfigError
from nicu_arm.robot_config import load_robot


def _config(tmp_path: Path, camera: dict[str, object] | None) -> Path:
    document = yaml.safe_load((ROBOTS_DIR / "nicu.yaml").read_text())
    if camera is None:
        document.pop("camera")
    else:
        document["camera"] = camera
    path = tmp_path / "arm.yaml"  # its URDF is found in urdf/
    path.write_text(yaml.safe_dump(document))
    return path


MARKER = {
    "dictionary": "DICT_4X4_50",
    "id": 3,
    "size_m": 0.04,
    "xyz": [0, 0, 0.05],
    "rpy": [0, 0, 0],
}


def test_the_image_settings_have_defaults_and_the_marker_is_read(tmp_path: Path) -> None:
    camera = load_robot(_config(tmp_path, {"link": "head_camera", "marker": MARKER})).camera
    assert camera is not None
    assert (camera.width, camera.height, camera.vertical_fov_deg) == (1280, 960, 80.0)
    assert (camera.marker.marker_id, camera.marker.size_m) == (3, 0.04)
    assert load_robot(_config(tmp_path, None)).camera is None
    assert load_robot("suralp").camera is None


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({"vertical_fov_deg": 0}, "camera.vertical_fov_deg"),
        ({"width": 8}, "camera.width"),
        ({"marker": {**MARKER, "size_m": 0}}, "camera.marker.size_m"),
        ({"marker": {**MARKER, "xyz": [0, 0]}}, "camera.marker.xyz"),
        ({"lens": "wide"}, "camera.lens"),
    ],
)
def test_a_wrong_camera_section_names_the_field(
    tmp_path: Path, change: dict[str, object], field: str
) -> None:
    with pytest.raises(ConfigError) as caught:
        load_robot(_config(tmp_path, {"link": "head_camera", "marker": MARKER, **change}))
    assert field in str(caught.value)
