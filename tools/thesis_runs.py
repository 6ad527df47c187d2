"""Single long runs for the thesis report: learning curves by lines, or by samples.

:func:`run_lines` trains a line-based method until it has explored ``lines`` lines, testing
every ``test_every_lines`` lines on the fixed, seen and dense sets (the thesis tested every 200
lines, 4.3); :func:`run_samples` is :func:`nicu_arm.sweep.trial.run_job` for methods without
lines. Both return the curve as rows ``[samples, lines, fixed_mm, seen_mm, dense_mm]`` with the
samples and wall time. They run in worker processes, so they take and return plain data.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from nicu_arm.learning.babbling_run import BabblingRun
from nicu_arm.learning.kinematic_arms import UrdfArm
from nicu_arm.learning.methods import make_method
from nicu_arm.learning.run_setup import evaluator_for
from nicu_arm.robot_config import load_robot
from nicu_arm.sweep.trial import Job, run_job

__all__ = ["Curve", "LineJob", "run_lines", "run_samples"]


@dataclass(frozen=True)
class LineJob:
    """A line-budget run on a robot's URDF kinematics."""

    robot: str
    method: str
    hyper: dict[str, Any]
    seed: int
    lines: int
    test_every_lines: int = 200


@dataclass(frozen=True)
class Curve:
    """Tests of one run (rows ``[samples, lines, fixed_mm, seen_mm, dense_mm]``) and its cost."""

    rows: list[list[float]]
    samples: int
    lines: int
    wall_s: float

    def last(self, column: int) -> float:
        """The last test's value in ``column`` (2 fixed, 3 seen, 4 dense; mm)."""
        return float(self.rows[-1][column])


def run_lines(job: LineJob) -> Curve:
    """Train until ``job.lines`` lines are explored, testing every ``test_every_lines``."""
    robot = load_robot(job.robot)
    arm = UrdfArm(robot)
    evaluator = evaluator_for(robot, arm.joint_ranges)
    evaluator.rng = np.random.default_rng(777 + job.seed)
    method = make_method(job.method, arm.joint_ranges, arm.home, job.seed, **job.hyper)
    run = BabblingRun(arm, method)
    rows: list[list[float]] = []
    next_test = job.test_every_lines
    start = time.perf_counter()
    while method.lines < job.lines:
        run.run(1)
        if method.lines >= next_test:
            next_test += job.test_every_lines
            stats = evaluator.evaluate(method.predict, run.reached.positions[: run.reached.size])
            rows.append(
                [
                    run.samples,
                    method.lines,
                    stats["fixed"].mean,
                    stats["seen"].mean,
                    stats["dense"].mean,
                ]
            )
    return Curve(rows, run.samples, method.lines, time.perf_counter() - start)


def run_samples(job: Job) -> Curve:
    """A sample-budget run (any method) as a :class:`Curve`."""
    result = run_job(job)
    return Curve(result.curve, result.samples, result.lines, result.wall_s)
