"""`--sensor camera` on babble and reach, `reach --marker` and the camera's picture."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np
import pytest
from reaching import reachable_goal

from nicu_arm.cli import main
from nicu_arm.learning.model import load_model


def test_babble_with_the_camera_records_the_sensor_and_counts_unseen_samples(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "run"
    args = ["babble", "--samples", "60", "--method", "thesis", "--out", str(out)]
    picture = tmp_path / "view.png"
    assert main([*args, "--sensor", "camera", "--render", str(picture)]) == 0
    image = cv2.imread(str(picture))
    assert image is not None and image.shape[:2] == (960, 1280)
    run = json.loads((out / "run.json").read_text())
    assert run["sensor"] == "camera"
    assert load_model(out / "weights.npz").meta["sensor"] == "camera"
    unseen = run["faults"].get("skipped_MarkerNotSeenError", 0)
    assert run["failures"] >= unseen
    out = capsys.readouterr().out
    assert f"{run['samples']} samples; skipped: " in out and "Error" not in out
    assert (f"marker not seen {unseen}" in out) == (unseen > 0)


def test_reach_a_marker_the_camera_sees(
    nicu_weights: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """The goal is the target marker as the camera sees it, a standoff out of its face."""
    placed = np.array(reachable_goal())
    picture = tmp_path / "view.png"
    code = main(
        [
            "reach",
            "--weights",
            str(nicu_weights),
            "--sensor",
            "camera",
            "--marker",
            "3",
            "--target-at",
            *[str(v) for v in placed],
            "--standoff",
            "0.01",
            "--json",
            "--render",
            str(picture),
        ]
    )
    result = json.loads(capsys.readouterr().out.splitlines()[-1])
    assert code in (0, 3)
    assert 0.005 < np.linalg.norm(np.array(result["target"]) - placed) < 0.016
    assert result["world_error_mm"] < 10.0
    image = cv2.imread(str(picture))
    assert image is not None and image.shape[:2] == (960, 1280)


def test_babble_render_needs_the_camera(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["babble", "--samples", "5", "--render", str(tmp_path / "v.png")]) == 2
    assert "needs --sensor camera" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--marker", "3"], "--marker needs --sensor camera"),
        (["--sensor", "camera", "--marker", "7"], "is the one on the hand"),
        (["--target-at", "0.2", "-0.3", "0.0"], "need --marker ID"),
        (["--sensor", "camera", "--marker", "3", "0.2", "-0.3", "0.0"], "not both"),
        (
            [
                "--sensor",
                "camera",
                "--marker",
                "3",
                "--port",
                "/dev/ttyNOPE",
                "--target-at",
                "0",
                "0",
                "0",
            ],
            "--target-at places a marker in the simulator",
        ),
    ],
)
def test_marker_options_that_do_not_go_together(
    nicu_weights: Path, capsys: pytest.CaptureFixture[str], extra: list[str], message: str
) -> None:
    assert main(["reach", "--weights", str(nicu_weights), *extra]) == 2
    assert message in capsys.readouterr().err
