"""``tools/bench_servo.py``: its reference servo obeys the published equations; its report."""

from __future__ import annotations

import importlib
import json
import math
from pathlib import Path
from types import ModuleType

import pytest

ROOT = Path(__file__).resolve().parents[2]
MASS, LENGTH = 0.567, 0.105


@pytest.fixture
def tool(monkeypatch: pytest.MonkeyPatch) -> ModuleType:
    monkeypatch.syspath_prepend(str(ROOT))  # tools/ runs from the repository root
    return importlib.import_module("tools.bench_servo")


def test_reference_hold_sags_to_the_static_prediction(tool: ModuleType) -> None:
    """Raised slowly and held, the reference rests within the friction band: no lower than the
    static prediction from below, above the frictionless sag."""
    servo = tool.reference_servo(32, 12.0, MASS, LENGTH)
    for k in range(int(6.0 / 1e-3)):
        goal, enabled = tool.raise_and_hold(k * 1e-3)
        servo.step(goal, enabled, 1e-3)
    sag = math.pi / 2 - servo.angle
    stiffness = 0.158 * 32 * 12.0 * servo.kt / servo.resistance  # N*m/rad, unsaturated
    frictionless = MASS * 9.81 * LENGTH / stiffness
    static = servo.static_sag(math.pi / 2)
    assert abs(servo.velocity) < 1e-3
    assert frictionless < sag <= static * 1.001
    assert sag == pytest.approx(static, rel=0.10)


def test_reference_limp_arm_comes_to_rest_through_its_gearbox(tool: ModuleType) -> None:
    """Dropped at -pi/2, the identified gearbox stops the arm within seconds; without friction
    the pendulum would swing on undamped."""
    servo = tool.reference_servo(32, 12.0, MASS, LENGTH)
    servo.angle = -math.pi / 2
    for _ in range(4000):
        servo.step(0.0, False, 1e-3)
    assert abs(servo.velocity) < 0.05
    assert abs(servo.angle) < 0.5


def test_json_report_has_every_run_and_the_hold(
    tool: ModuleType, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr(tool, "DURATION_S", 0.3)
    monkeypatch.setattr(tool, "HOLD_DURATION_S", 2.6)
    assert tool.main(["--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    runs = report["runs"]
    assert [(r["trajectory"], r["p_gain"]) for r in runs] == [
        (name, p) for name in ("sin_time_square", "up_and_down", "lift_and_drop") for p in (32, 8)
    ]
    for run in runs:
        assert 0 <= run["mae_rad"] < 0.5 and 0 <= run["ideal_mae_rad"] < 0.5
    assert set(report["hold"]) == {
        "static_sag_rad",
        "reference_sag_rad",
        "sag_rad",
        "ideal_sag_rad",
    }
    assert report["hold"]["static_sag_rad"] == pytest.approx(0.034, abs=0.002)
