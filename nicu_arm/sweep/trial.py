"""One training run of a sweep: a method with hyper-parameters and a seed on one arm.

:func:`run_job` is what a worker executes (a local process or a Dask worker): it builds the
arm, trains for ``samples`` movements and tests the network every ``test_every`` samples on the
robot's fixed, seen and dense sets (:func:`nicu_arm.learning.run_setup.evaluator_for`; errors in mm,
the distance between a goal and where the network's joint angles put the hand, by URDF forward
kinematics). It returns the three measures a sweep can optimise:

* ``final_mm``: the fixed-set mean error at the last test;
* ``mean_over_tests_mm`` (and ``std_over_tests_mm``): the thesis' measure, the mean (standard
  deviation) of the fixed-set mean error over the tests after settling, i.e. those at or after
  ``settle`` × ``samples`` (the thesis tested every 2,000 of 50,000 iterations, 4.4.1);
* ``dense_mm``: the dense-set mean error at the last test.

The arm is ``kinematic`` (the robot's URDF forward kinematics,
:class:`~nicu_arm.learning.kinematic_arms.UrdfArm`) or ``sim`` (the simulated arm behind the
virtual Dynamixel bus, through the whole stack; it uses ``$NICU_ARM_HOME`` for its calibration).
"""

from __future__ import annotations

import functools
import time
from contextlib import ExitStack
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from nicu_arm.learning.babbling_arm import BabblingArm
from nicu_arm.learning.babbling_run import BabblingRun
from nicu_arm.learning.evaluation import Evaluator
from nicu_arm.learning.kinematic_arms import UrdfArm
from nicu_arm.learning.methods import make_method
from nicu_arm.learning.run_setup import evaluator_for
from nicu_arm.robot_config import load_robot
from nicu_arm.sweep.choices import BACKENDS

__all__ = ["Job", "JobResult", "run_job"]


@dataclass(frozen=True)
class Job:
    """What a worker needs: robot config name, backend (``arm``: one of
    :data:`~nicu_arm.sweep.choices.BACKENDS`), method, hyper-parameters, seed, budget.

    ``samples`` are successful movements; ``test_every`` samples between tests; ``settle`` the
    fraction of ``samples`` before which tests do not count towards ``mean_over_tests_mm``.
    """

    robot: str
    arm: str
    method: str
    hyper: dict[str, Any]
    seed: int
    samples: int
    test_every: int
    settle: float = 0.2

    def __post_init__(self) -> None:
        if self.samples < 1 or self.test_every < 1:
            raise ValueError(f"samples and test_every must be at least 1, got {self}")
        if not 0.0 <= self.settle < 1.0:
            raise ValueError(f"settle must be in [0, 1), got {self.settle}")


@dataclass
class JobResult:
    """The measures of one run (mm), its size and its cost: ``wall_s`` seconds in all,
    ``samples_per_s`` the training rate (tests excluded). ``curve`` lists every test as
    ``[samples, lines, fixed_mm, seen_mm, dense_mm]``."""

    seed: int
    final_mm: float
    mean_over_tests_mm: float
    std_over_tests_mm: float
    dense_mm: float
    seen_mm: float
    samples: int
    lines: int
    wall_s: float
    samples_per_s: float
    curve: list[list[float]] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        """JSON-able fields."""
        return asdict(self)


def _open_arm(job: Job, stack: ExitStack) -> BabblingArm:
    robot = load_robot(job.robot)
    if job.arm == "kinematic":
        return UrdfArm(robot)
    if job.arm == "sim":
        from nicu_arm.backends import open_session
        from nicu_arm.learning.learned_joints import LearnedJoints
        from nicu_arm.simulator import SimSpec

        port = SimSpec(job.robot).port_string()
        session = stack.enter_context(open_session(robot, port))
        return LearnedJoints(session.arm)
    raise ValueError(f"unknown backend {job.arm!r}; choose one of {BACKENDS}")


@functools.lru_cache(maxsize=8)
def _goal_sets(robot_name: str, ranges: tuple[tuple[float, float], ...]) -> Evaluator:
    """The robot's dense and fixed sets, built once per process (they never change)."""
    return evaluator_for(load_robot(robot_name), np.array(ranges))


def _evaluator(robot_name: str, joint_ranges: np.ndarray, seed: int) -> Evaluator:
    """A fresh evaluator on the cached sets; its seen set is drawn with ``777 + seed``."""
    cached = _goal_sets(robot_name, tuple(map(tuple, joint_ranges.tolist())))
    return Evaluator(cached.forward, cached.sets["dense"], cached.sets["fixed"], seed=777 + seed)


def run_job(job: Job) -> JobResult:
    """Train and test as the module docstring says; raises what the arm or method raises."""
    with ExitStack() as stack:
        arm = _open_arm(job, stack)
        evaluator = _evaluator(job.robot, np.asarray(arm.joint_ranges), job.seed)
        method = make_method(job.method, arm.joint_ranges, arm.home, job.seed, **job.hyper)
        run = BabblingRun(arm, method)
        curve: list[list[float]] = []
        test_time = 0.0
        start = time.perf_counter()
        while run.samples < job.samples:
            run.run(min(job.test_every, job.samples - run.samples))
            tested = time.perf_counter()
            reached = run.reached.positions[: run.reached.size]
            stats = evaluator.evaluate(method.predict, reached)
            curve.append(
                [
                    run.samples,
                    method.lines,
                    stats["fixed"].mean,
                    stats["seen"].mean,
                    stats["dense"].mean,
                ]
            )
            test_time += time.perf_counter() - tested
        wall = time.perf_counter() - start
    settled = [row[2] for row in curve if row[0] >= job.settle * job.samples] or [curve[-1][2]]
    return JobResult(
        seed=job.seed,
        final_mm=curve[-1][2],
        mean_over_tests_mm=float(np.mean(settled)),
        std_over_tests_mm=float(np.std(settled)),
        dense_mm=curve[-1][4],
        seen_mm=curve[-1][3],
        samples=run.samples,
        lines=method.lines,
        wall_s=wall,
        samples_per_s=run.samples / max(wall - test_time, 1e-9),
        curve=curve,
    )
