"""Where the simulated NICU comes to rest after a move, on each motor (``servo=ideal`` and ``dc``).

Three figures per motor, through ``Arm.move`` on the in-process simulator, babbling-sized steps
(each learned joint within +-0.05 rad, the default learner's largest step):

- ``drift_mm``: how far the hand (the world's, mm) still moves in the 0.5 s after a move from
  home has returned (a move ends when no servo reads Moving);
- ``rest_error_ticks``: each learned joint's mean distance from its goal at the end of those
  moves (ticks of 2*pi/4096 rad);
- ``repeat_mm``: random joint targets inside the ranges, each reached twice from a different
  random earlier target: the distance between the two hand positions at rest (mm). The ideal
  motor rests where it is told; the DC motor anywhere in its friction band, depending on how it
  got there.

Usage::

    python -m tools.bench_rest [--moves 200] [--targets 100] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
from typing import Any

import numpy as np

from nicu_arm.backends import Session, open_session
from nicu_arm.robot_config import load_robot
from nicu_arm.simulator.spec import SERVOS

STEP_RAD = 0.05
"""The largest step per learned joint (rad), the default learner's."""
LATER_S = 0.5
"""Simulated seconds after a move at which the hand is read again."""
TICK = 2 * np.pi / 4096


def _figures(values: list[float]) -> dict[str, float]:
    array = np.array(values)
    return {
        "mean": float(array.mean()),
        "median": float(np.median(array)),
        "p95": float(np.percentile(array, 95)),
        "max": float(array.max()),
    }


def after_moves(session: Session, moves: int) -> dict[str, Any]:
    """The hand's drift after each of ``moves`` steps from home, and the joints' rest errors."""
    arm, simulator = session.arm, session.simulator
    world = simulator.pybullet_world()
    robot = arm.robot
    columns = arm.learned_columns
    home = np.array([robot.home[j.name] for j in robot.joints])
    arm.move(home)
    rng = np.random.default_rng(1)
    drift, errors = [], []
    for _ in range(moves):
        target = home.copy()
        target[columns] += rng.uniform(-STEP_RAD, STEP_RAD, len(columns))
        arm.move(target)
        at_end = simulator.hand_position().copy()
        angles = np.array([world.joint_angle(j.urdf_joint) for j in robot.joints])
        errors.append(np.abs(angles - target)[columns] / TICK)
        simulator.bus.wait(LATER_S)
        drift.append(1000 * float(np.linalg.norm(simulator.hand_position() - at_end)))
    names = [robot.joints[c].name for c in columns]
    mean_errors = np.mean(errors, axis=0)
    return {
        "drift_mm": _figures(drift),
        "rest_error_ticks": {n: float(e) for n, e in zip(names, mean_errors, strict=True)},
    }


def repeatability(session: Session, targets: int) -> dict[str, float]:
    """The distance (mm) between the hand's two rests at each of ``targets`` joint targets."""
    arm, simulator = session.arm, session.simulator
    robot = arm.robot
    columns = arm.learned_columns
    limits = arm.policy.limits[columns]
    home = np.array([robot.home[j.name] for j in robot.joints])
    rng = np.random.default_rng(7)
    spread = []
    for _ in range(targets):
        target = home.copy()
        target[columns] = rng.uniform(limits[:, 0] + STEP_RAD, limits[:, 1] - STEP_RAD)
        rests = []
        for _ in range(2):
            before = target.copy()
            before[columns] += rng.uniform(-STEP_RAD, STEP_RAD, len(columns))
            arm.move(before)
            arm.move(target)
            rests.append(simulator.hand_position().copy())
        spread.append(1000 * float(np.linalg.norm(rests[0] - rests[1])))
    return _figures(spread)


def bench(moves: int, targets: int) -> dict[str, dict[str, Any]]:
    """The figures on each motor, NICU's simulator with a fresh calibration each."""
    robot = load_robot("nicu")
    results: dict[str, dict[str, Any]] = {}
    saved = os.environ.get("NICU_ARM_HOME")
    with tempfile.TemporaryDirectory() as home:
        os.environ["NICU_ARM_HOME"] = home  # the sim calibration goes there, not to the user's
        try:
            for servo in SERVOS:
                with open_session(robot, f"sim:nicu?servo={servo}") as session:
                    figures = after_moves(session, moves)
                    figures["repeat_mm"] = repeatability(session, targets)
                results[servo] = figures
        finally:
            if saved is None:
                del os.environ["NICU_ARM_HOME"]
            else:
                os.environ["NICU_ARM_HOME"] = saved
    return results


def main(argv: list[str] | None = None) -> int:
    first_paragraph = (__doc__ or "").strip().split("\n\n")[0]
    parser = argparse.ArgumentParser(
        prog="python -m tools.bench_rest",
        description=" ".join(first_paragraph.split()).replace("``", "`"),
    )
    parser.add_argument("--moves", type=int, default=200, help="steps from home (default 200)")
    parser.add_argument("--targets", type=int, default=100, help="targets reached twice (100)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args(argv)
    if args.moves < 1 or args.targets < 1:
        parser.error("--moves and --targets must be at least 1")
    results = bench(args.moves, args.targets)
    if args.json:
        print(json.dumps(results))
        return 0
    for servo, figures in results.items():
        drift, repeat = figures["drift_mm"], figures["repeat_mm"]
        errors = ", ".join(f"{n} {e:.2f}" for n, e in figures["rest_error_ticks"].items())
        print(f"servo={servo}")
        print(f"  hand drift after a move (mm): mean {drift['mean']:.3f}, p95 {drift['p95']:.3f}")
        print(f"  rest error (ticks, mean): {errors}")
        print(
            f"  rest from two approaches apart (mm): mean {repeat['mean']:.2f}, median "
            f"{repeat['median']:.2f}, p95 {repeat['p95']:.2f}, max {repeat['max']:.2f}"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
