"""Shared fixtures: a private data directory per test, and NICU weights trained once."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from nicu_arm.calibration import nominal_sim_calibration
from nicu_arm.learning import BabblingRun, make_method
from nicu_arm.learning.run_setup import evaluator_for, ground_truth
from nicu_arm.robot_config import load_robot


@pytest.fixture(autouse=True)
def data_home(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """Every test gets its own $NICU_ARM_HOME (calibrations, runs)."""
    home = tmp_path / "nicu-arm-home"
    monkeypatch.setenv("NICU_ARM_HOME", str(home))
    return home


class KinematicNicu:
    """The NICU's learned joints with the hand from forward kinematics: a fast training arm."""

    def __init__(
        self, forward: Callable[[np.ndarray], np.ndarray], ranges: np.ndarray, home: np.ndarray
    ) -> None:
        self._forward = forward
        self.joint_ranges = ranges
        self.home = home

    def move(self, q: np.ndarray) -> np.ndarray:
        return self._forward(q)


@pytest.fixture(scope="session")
def nicu_weights(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A `default` model trained for 4,000 samples on the NICU's kinematics (a few seconds)."""
    robot = load_robot("nicu")
    ranges = np.array([j.limits for j in robot.learn_joints])
    home = np.array([robot.home[j.name] for j in robot.learn_joints])
    arm = KinematicNicu(ground_truth(robot), ranges, home)
    run = BabblingRun(
        arm, make_method("default", ranges, home, seed=1), evaluator_for(robot, ranges)
    )
    run.run(4000)
    path = tmp_path_factory.mktemp("weights") / "weights.npz"
    run.save_model(
        path,
        robot="nicu",
        joint_names=[j.name for j in robot.learn_joints],
        calibration=nominal_sim_calibration(robot).to_document(),
    )
    return path
