"""The hand-sensor registry: the command line and the backends know sensors only through it."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from nicu_arm import sensors
from nicu_arm.backends import open_session
from nicu_arm.cli import main
from nicu_arm.errors import UsageError
from nicu_arm.robot_config import load_robot
from nicu_arm.sensors import SENSORS, SensorContext, SensorKind, build_sensor, sensor_kind
from nicu_arm.sensors.world import WorldHandSensor

OFFSET_M = np.array([0.0, 0.0, 0.01])


class RaisedHand:
    """A made-up sensor for the test: the true hand, 1 cm higher."""

    def __init__(self, context: SensorContext) -> None:
        assert context.simulator is not None
        self._truth = WorldHandSensor(context.simulator)

    def hand_position(self, joints: np.ndarray) -> np.ndarray:
        return self._truth.hand_position(joints) + OFFSET_M


@pytest.fixture
def raised_hand(monkeypatch: pytest.MonkeyPatch) -> SensorKind:
    kind = SensorKind("raised", "the true hand, 1 cm higher", RaisedHand, needs_simulator=True)
    monkeypatch.setitem(SENSORS, kind.name, kind)
    return kind


def test_a_new_sensor_is_one_registry_entry_away_from_babble(
    raised_hand: SensorKind, tmp_path: Path
) -> None:
    out = tmp_path / "run"
    args = ["babble", "--samples", "40", "--method", "thesis", "--sensor", "raised"]
    assert main([*args, "--out", str(out)]) == 0
    assert json.loads((out / "run.json").read_text())["sensor"] == "raised"


def test_the_session_builds_the_sensor_it_is_asked_for(raised_hand: SensorKind) -> None:
    robot = load_robot("nicu")
    with open_session(robot, "sim:nicu", sensor="raised") as session:
        assert session.sensor is raised_hand
        joints = session.arm.read_joints()
        truth = session.simulator.hand_position()
        np.testing.assert_allclose(session.arm.sensor.hand_position(joints), truth + OFFSET_M)


def test_an_unknown_sensor_names_the_known_ones() -> None:
    with pytest.raises(UsageError, match="known: world, kinematic, camera"):
        sensor_kind("sonar")


def test_a_simulator_only_sensor_on_a_real_bus_names_what_a_real_arm_has() -> None:
    context = SensorContext(load_robot("nicu"), "serial", None)
    with pytest.raises(UsageError, match="a real arm has --sensor kinematic or camera"):
        build_sensor(sensor_kind("world"), context)


def test_every_registered_sensor_says_what_it_is() -> None:
    assert list(sensors.SENSORS) == ["world", "kinematic", "camera"]
    for name, kind in sensors.SENSORS.items():
        assert kind.name == name and kind.help
    assert [k.name for k in SENSORS.values() if k.reports_truth] == ["world"]
    assert [k.name for k in SENSORS.values() if k.sees_markers] == ["camera"]
