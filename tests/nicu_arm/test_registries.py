"""Adding a robot or a learning method is one file and at most one registry line: a new entry is
picked up by the command line as it is (the sensors' and servo models' twins of these tests are
in tests/nicu_arm/sensors and tests/hal/test_servos.py)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from firmware_config import ROBOTS_DIR
from nicu_arm import robot_config
from nicu_arm.cli import main
from nicu_arm.learning.methods import METHODS
from nicu_arm.learning.methods.thesis import ThesisMethod


def test_a_robot_is_its_config_file_in_the_robots_folder(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    robots = tmp_path / "robots"
    robots.mkdir()
    shutil.copy(ROBOTS_DIR / "planar5.yaml", robots / "planar5.yaml")
    text = (ROBOTS_DIR / "planar5.yaml").read_text().replace("name: planar5", "name: planar5b")
    (robots / "planar5b.yaml").write_text(text)
    monkeypatch.setattr(robot_config, "ROBOTS_DIR", robots)
    assert robot_config.known_robots() == ["planar5", "planar5b"]
    out = tmp_path / "run"
    args = ["babble", "--robot", "planar5b", "--samples", "40", "--method", "thesis"]
    assert main([*args, "--out", str(out)]) == 0
    assert json.loads((out / "run.json").read_text())["robot"] == "planar5b"
    with pytest.raises(SystemExit):
        main(["babble", "--help"])
    assert "planar5, planar5b" in capsys.readouterr().out


class EchoThesis(ThesisMethod):
    """The thesis method under another name: a stand-in for a new method."""

    name = "echo"


def test_a_method_is_one_class_in_the_methods_registry(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setitem(METHODS, EchoThesis.name, EchoThesis)
    out = tmp_path / "run"
    assert main(["babble", "--samples", "40", "--method", "echo", "--out", str(out)]) == 0
    assert json.loads((out / "run.json").read_text())["method"] == "echo"
