"""``reach`` gives points that work: its help's examples lie inside the middle of each robot's
learning ranges, and a refused goal names the nearest point the arm explored."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from nicu_arm.cli import EXIT_FAILURE, build_parser, main
from nicu_arm.cli.reach import EXAMPLE_GOALS
from nicu_arm.learning.model import load_model
from nicu_arm.learning.run_setup import ground_truth
from nicu_arm.robot_config import known_robots, load_robot


def _reach_help() -> str:
    parser = build_parser()
    commands = parser._subparsers._group_actions[0].choices  # type: ignore[union-attr]
    return " ".join(commands["reach"].format_help().split())


@pytest.mark.parametrize(("robot_name", "goal"), sorted(EXAMPLE_GOALS.items()))
def test_each_example_of_the_help_is_inside_the_middle_of_the_learning_ranges(
    robot_name: str, goal: tuple[float, float, float]
) -> None:
    """Within 5 mm of the hand at some posture in the middle 80 % of every learning range, where
    a default babble explores (the margin before a goal is refused is 20 mm)."""
    assert robot_name in known_robots()
    robot = load_robot(robot_name)
    ranges = np.array([j.limits for j in robot.learn_joints])
    unit = np.random.default_rng(0).uniform(0.1, 0.9, (50_000, len(ranges)))
    hands = ground_truth(robot)(ranges[:, 0] + unit * (ranges[:, 1] - ranges[:, 0]))
    assert np.linalg.norm(hands - np.array(goal), axis=1).min() < 0.005
    x, y, z = goal
    command = f"nicu-arm reach {x:g} {y:g} {z:g}" + (
        "" if robot_name == "nicu" else f" --robot {robot_name}"
    )
    assert command in _reach_help()


def test_a_refused_goal_names_the_nearest_explored_point_and_its_distance(
    nicu_weights: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    goal = np.array([0.5, 0.5, 0.5])
    code = main(["reach", *map(str, goal), "--weights", str(nicu_weights), "--dry-run"])
    assert code == EXIT_FAILURE
    error = capsys.readouterr().err
    found = re.search(
        r"nearest point the arm reached while learning is \(([-\d.]+), ([-\d.]+), ([-\d.]+)\) m, "
        r"(\d+) mm away",
        error,
    )
    assert found, error
    explored = load_model(nicu_weights).explored
    distances = np.linalg.norm(explored - goal, axis=1)
    nearest = explored[np.argmin(distances)]
    assert np.allclose([float(v) for v in found.groups()[:3]], nearest, atol=0.0005)
    assert int(found.group(4)) == round(distances.min() * 1000)
    assert "--nearest" in error
