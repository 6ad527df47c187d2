"""``tools/bench_rest.py``: where the simulated NICU rests after a move, on both motors."""

from __future__ import annotations

import importlib
import json
from pathlib import Path
from types import ModuleType

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def tool(monkeypatch: pytest.MonkeyPatch) -> ModuleType:
    monkeypatch.syspath_prepend(str(ROOT))  # tools/ runs from the repository root
    return importlib.import_module("tools.bench_rest")


def test_the_ideal_motor_rests_where_told_and_the_dc_motor_in_its_band(
    tool: ModuleType, capsys: pytest.CaptureFixture[str]
) -> None:
    assert tool.main(["--moves", "3", "--targets", "3", "--json"]) == 0
    results = json.loads(capsys.readouterr().out)
    assert set(results) == {"ideal", "dc"}
    ideal, dc = results["ideal"], results["dc"]
    assert set(ideal["rest_error_ticks"]) == {"arm_yaw", "shoulder_pitch", "shoulder_roll", "elbow"}
    assert ideal["repeat_mm"]["max"] < 0.1
    assert dc["repeat_mm"]["mean"] > 10 * ideal["repeat_mm"]["mean"] + 0.1
    assert dc["rest_error_ticks"]["shoulder_pitch"] > 2  # the loop's sag under the arm's weight


def test_counts_below_one_are_usage_errors(tool: ModuleType) -> None:
    with pytest.raises(SystemExit) as exit_info:
        tool.main(["--moves", "0"])
    assert exit_info.value.code == 2
