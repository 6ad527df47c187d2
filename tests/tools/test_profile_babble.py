"""``tools/profile_babble.py``: a short babble under its timers reports every part and leaves the
code as it was."""

from __future__ import annotations

import importlib
import re
from pathlib import Path
from types import ModuleType

import pytest

from nicu_arm.arm import Arm

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def profile_babble(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> ModuleType:
    """The tool's module, imported from the repository root as a fresh clone has it, with
    ``NICU_ARM_HOME`` in ``tmp_path``."""
    monkeypatch.setenv("NICU_ARM_HOME", str(tmp_path))
    monkeypatch.syspath_prepend(str(ROOT))  # tools/ runs from the repository root
    return importlib.import_module("tools.profile_babble")


def test_a_short_babble_reports_where_its_time_went(
    profile_babble: ModuleType, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    move = Arm.move
    assert profile_babble.run(["--samples", "30", "--out", str(tmp_path / "run")]) == 0
    report = capsys.readouterr().out
    moves = re.search(r"Arm\.move +([\d.]+) +\(([\d,]+) calls\)", report)
    steps = re.search(r"PyBullet steps +([\d.]+) +\(([\d,]+) calls\)", report)
    assert moves is not None and steps is not None, report
    assert int(moves.group(2).replace(",", "")) >= 30
    assert int(steps.group(2).replace(",", "")) > 30 and float(steps.group(1)) > 0
    assert Arm.move is move  # the timers are gone again
    assert (tmp_path / "run" / "weights.npz").is_file()


def test_another_checkout_is_timed_in_a_fresh_process_on_its_own_code(
    profile_babble: ModuleType, tmp_path: Path, capfd: pytest.CaptureFixture[str]
) -> None:
    argv = ["--tree", str(ROOT), "--samples", "30", "--out", str(tmp_path / "run")]
    assert profile_babble.run(argv) == 0
    report = capfd.readouterr().out
    assert re.search(r"Arm\.move +[\d.]+ +\([\d,]+ calls\)", report), report
    assert (tmp_path / "run" / "weights.npz").is_file()


def test_a_tree_that_is_not_a_checkout_is_named(profile_babble: ModuleType, tmp_path: Path) -> None:
    with pytest.raises(SystemExit, match=f"--tree {tmp_path}: not a checkout"):
        profile_babble.run(["--tree", str(tmp_path), "--samples", "30"])


def test_a_part_the_code_lacks_is_reported_absent(
    profile_babble: ModuleType,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    missing = ("older code's part", "nicu_arm.no_such_module", "Thing", "method")
    monkeypatch.setattr(profile_babble, "_TIMED", [*profile_babble._TIMED, missing])
    assert profile_babble.run(["--samples", "30", "--out", str(tmp_path / "run")]) == 0
    assert re.search(r"older code's part +absent in this code", capsys.readouterr().out)
