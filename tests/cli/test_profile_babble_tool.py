"""``tools/profile_babble.py``: a short babble under its timers reports every part and leaves the
code as it was."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from nicu_arm.arm import Arm
from tools import profile_babble


def test_a_short_babble_reports_where_its_time_went(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setenv("NICU_ARM_HOME", str(tmp_path))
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
