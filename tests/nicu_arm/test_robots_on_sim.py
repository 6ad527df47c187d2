"""Every seed robot babbles and reaches on the simulator with its defaults, as a user runs it."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from nicu_arm.cli import main
from nicu_arm.learning.goal_sets import dense_set
from nicu_arm.learning.model import load_model
from nicu_arm.learning.run_setup import ground_truth
from nicu_arm.robot_config import known_robots, load_robot

SAMPLES = 1500
"""A short babble: enough to learn the coarse map, a few seconds of simulation per robot."""

REACH_GOALS = 8


def _babble(robot: str, out: Path) -> dict:
    assert main(["babble", "--robot", robot, "--samples", str(SAMPLES), "--out", str(out)]) == 0
    return json.loads((out / "run.json").read_text())


def _reach_summary(
    capsys: pytest.CaptureFixture[str], robot: str, goals: Path, weights: Path, *extra: str
) -> dict:
    capsys.readouterr()
    main(
        [
            "reach",
            "--file",
            str(goals),
            "--robot",
            robot,
            "--weights",
            str(weights),
            "--json",
            *extra,
        ]
    )
    lines = [json.loads(line) for line in capsys.readouterr().out.splitlines() if line.strip()]
    return next(line for line in lines if line.get("summary"))


@pytest.mark.parametrize("robot_name", known_robots())
def test_short_babble_makes_progress_and_reach_works_after_it(
    robot_name: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Fewer than 5 % of the samples skipped; the network beats the untrained one (which answers
    the home posture for every goal) by half on the dense set; closed-loop reach on points the
    arm explored refuses none and ends closer than the open-loop move."""
    out = tmp_path / "run"
    run = _babble(robot_name, out)
    skipped = {k: v for k, v in run["faults"].items() if k.startswith("skipped_")}
    assert run["samples"] == SAMPLES
    assert sum(skipped.values()) < 0.05 * SAMPLES, skipped

    robot = load_robot(robot_name)
    forward = ground_truth(robot)
    ranges = np.array([j.limits for j in robot.learn_joints])
    home = np.array([robot.home[j.name] for j in robot.learn_joints])
    dense = dense_set(forward, ranges)
    untrained_mm = 1000 * float(np.mean(np.linalg.norm(dense - forward(home), axis=1)))
    assert run["last_evaluation"]["dense"]["mean"] < 0.5 * untrained_mm

    model = load_model(out / "weights.npz")
    picks = np.linspace(0, len(model.explored) - 1, REACH_GOALS).astype(int)
    goals = tmp_path / "goals.csv"
    goals.write_text("".join(f"{x:.6f},{y:.6f},{z:.6f}\n" for x, y, z in model.explored[picks]))
    weights = out / "weights.npz"
    closed = _reach_summary(capsys, robot_name, goals, weights)
    opened = _reach_summary(capsys, robot_name, goals, weights, "--open-loop")
    assert closed["refused"] == 0 and closed["reached"] == REACH_GOALS
    assert closed["median_mm"] < opened["median_mm"]
