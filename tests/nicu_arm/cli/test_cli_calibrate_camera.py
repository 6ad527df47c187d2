"""`nicu-arm calibrate-camera` on the simulator: the camera placed where the URDF has it, a
reality gap seen in the residual, intrinsics from a ChArUco board; what a real robot needs."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from nicu_arm.cli import main
from nicu_arm.robot_config import load_robot
from nicu_arm.vision.camera_files import camera_path, intrinsics_path, load_placement
from nicu_arm.vision.sim_camera import camera_intrinsics, urdf_camera_pose


def _residual(out: str) -> float:
    line = next(line for line in out.splitlines() if "residual RMS" in line)
    return float(line.split("residual RMS ")[1].split(" mm")[0])


def test_the_camera_is_placed_where_the_urdf_has_it(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["calibrate-camera", "--postures", "12"]) == 0
    residual = _residual(capsys.readouterr().out)
    placement = load_placement(camera_path("nicu", "sim"))
    assert placement.residual_mm == pytest.approx(residual, abs=0.01)
    assert residual < 3.0
    urdf = urdf_camera_pose(load_robot("nicu"))
    pose = placement.matrix()
    assert np.linalg.norm(pose[:3, 3] - urdf[:3, 3]) < 0.004
    turn = np.clip((np.trace(pose[:3, :3].T @ urdf[:3, :3]) - 1) / 2, -1, 1)
    assert math.degrees(math.acos(turn)) < 1.0
    np.testing.assert_allclose(pose[:3, :3] @ pose[:3, :3].T, np.eye(3), atol=1e-9)


def test_a_reality_gap_shows_in_the_residual(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """The kinematic side of the registration uses the nominal URDF, the world does not."""
    out = tmp_path / "camera.yaml"
    gap = ["--reality-gap", "links=0.01,offsets=2,seed=1"]
    assert main(["calibrate-camera", "--postures", "12", "--out", str(out), *gap]) == 0
    assert _residual(capsys.readouterr().out) > 3.0
    assert yaml.safe_load(out.read_text())["robot"] == "nicu"


def test_intrinsics_from_a_charuco_board_match_the_simulated_pinhole(
    capsys: pytest.CaptureFixture[str],
) -> None:
    assert main(["calibrate-camera", "--intrinsics", "--postures", "8"]) == 0
    saved = yaml.safe_load(intrinsics_path("nicu", "sim").read_text())
    truth = camera_intrinsics(load_robot("nicu").camera).matrix()  # type: ignore[arg-type]
    k = np.array(saved["camera_matrix"])
    assert k[0, 0] == pytest.approx(truth[0, 0], rel=0.02)
    assert k[1, 1] == pytest.approx(truth[1, 1], rel=0.02)
    assert abs(k[0, 2] - truth[0, 2]) < 10 and abs(k[1, 2] - truth[1, 2]) < 10
    assert saved["rms_px"] < 1.0
    assert "intrinsics from" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["calibrate-camera", "--camera", "0"], "drop --camera"),
        (["calibrate-camera", "--port", "/dev/ttyNOPE"], "needs --camera CAM"),
        (["calibrate-camera", "--postures", "3"], "at least 6"),
        (["calibrate-camera", "--robot", "planar5"], "has no camera"),
    ],
)
def test_options_that_do_not_fit(
    argv: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(argv) == 2
    assert message in capsys.readouterr().err


def test_a_real_robot_without_a_placement_says_what_to_run() -> None:
    from nicu_arm.errors import CameraError
    from nicu_arm.vision.real_camera import real_camera_sensor

    with pytest.raises(CameraError, match="no camera placement") as caught:
        real_camera_sensor(load_robot("nicu"), "serial")
    assert caught.value.hint is not None and "calibrate-camera" in caught.value.hint
