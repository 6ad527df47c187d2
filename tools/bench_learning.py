"""Benchmark the learning methods: dense-set error at sample budgets, wall time, vs the thesis.

Usage::

    python tools/bench_learning.py --arm chain --methods default thesis motor rolf \
        --seeds 0 1 2 --samples 10000 100000 --jobs 2

    python tools/bench_learning.py --arm sim:nicu --methods default thesis \
        --seeds 0 --samples 1000 3000 --jobs 2

``--arm`` is ``chain`` (the NICU-like kinematic chain of ``tests/learning_arms.py``), ``planar``
(Rolf's 5-DOF planar arm), ``urdf:ROBOT`` (URDF forward kinematics of a shipped robot config,
e.g. ``urdf:nicu``, learn joints and their limits), ``sim:ROBOT`` (the real simulator: PyBullet
arm behind the virtual Dynamixel bus, through the full ``Arm`` stack, in a temporary
``NICU_ARM_HOME``; slow, use ≤ 3,000 samples), or ``module:factory``: a callable returning an
object with the ``BabblingArm`` attributes (``joint_ranges``, ``home``, ``move``) and a
ground-truth ``forward(q_batch) -> (N, 3)`` used only to build and score the test sets.

Columns: errors are the mean over the dense set (1,000 goals from uniform joint samples) and over
the thesis-style fixed set (points ≥ 10 cm apart), median over seeds, in mm. ``step°`` is the
mean joint step, the mean over samples of ``max_j |q_t − q_{t−1}|`` in degrees (a proxy for
motion time; thesis-like methods make a few degrees). ``s/10k`` is wall time per 10,000 samples
(learner plus arm). On ``sim:`` arms also ``sim s/smp`` (simulated seconds of arm motion per
sample, the bus clock) and ``wall ms/smp``.
"""

from __future__ import annotations

import argparse
import importlib
import json
import sys
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

from nicu_arm.learning.evaluation import errors_mm  # noqa: E402
from nicu_arm.learning.methods import METHODS, make_method  # noqa: E402
from nicu_arm.learning.run import BabblingRun  # noqa: E402
from nicu_arm.learning.test_sets import dense_set, fixed_set  # noqa: E402

THESIS = (
    "thesis (NICU, V-REP): fixed set 24.7 mm, seen set 18.0 mm after 100,000 lines "
    "(~200,000 samples); single-layer perceptron plateau ~60 mm; ~7 samples/s"
)


class UrdfArm:
    """A kinematic arm from a robot config: URDF FK of the learn joints, home from the config."""

    def __init__(self, robot_name: str) -> None:
        from nicu_arm.kinematics import Kinematics
        from nicu_arm.robot_config import load_robot

        robot = load_robot(robot_name)
        self.kinematics = Kinematics.from_robot(robot)
        self.joint_ranges = np.array([j.limits for j in robot.learn_joints], dtype=float)
        self.home = np.array([robot.home[j.name] for j in robot.learn_joints], dtype=float)

    def forward(self, q: np.ndarray) -> np.ndarray:
        """Hand positions (N, 3) m in the base frame for joints (N, n) radians."""
        return np.atleast_2d(self.kinematics.forward(np.atleast_2d(q)))

    def move(self, q: np.ndarray) -> np.ndarray:
        """Hand position (3,) m for joints (n,) radians."""
        return self.forward(q)[0]


class SimArm:
    """The real simulator through the full stack; ``close()`` ends the session.

    ``now`` is the simulated time in seconds (the virtual bus clock). ``forward`` is the URDF
    ground truth of :func:`nicu_arm.learning.job.ground_truth` (for the test sets only).
    """

    def __init__(self, robot_name: str) -> None:
        import contextlib
        import os
        import tempfile

        from nicu_arm.backends import open_session
        from nicu_arm.learning.arm_adapter import LearnedJoints
        from nicu_arm.learning.job import ground_truth
        from nicu_arm.robot_config import load_robot

        os.environ["NICU_ARM_HOME"] = tempfile.mkdtemp(prefix="bench-learning-")
        robot = load_robot(robot_name)
        self._stack = contextlib.ExitStack()
        self.session = self._stack.enter_context(open_session(robot, "sim"))
        self._arm = LearnedJoints(self.session.arm)
        self.joint_ranges = self._arm.joint_ranges
        self.home = self._arm.home
        self.forward = ground_truth(robot)

    @property
    def now(self) -> float:
        """Simulated seconds so far."""
        assert self.session.hardware is not None
        return float(self.session.hardware.bus.now)

    def move(self, q: np.ndarray) -> np.ndarray:
        """Move the learned joints; the sensed hand position (3,) m."""
        return self._arm.move(q)

    def close(self) -> None:
        """Leave the arm limp and close the simulator."""
        self._stack.close()


class StepMeter:
    """Wraps an arm; accumulates ``max_j |q_t − q_{t−1}|`` (radians) over the moves."""

    def __init__(self, arm: Any) -> None:
        self.arm = arm
        self.joint_ranges = arm.joint_ranges
        self.home = arm.home
        self.previous: np.ndarray | None = None
        self.total = 0.0
        self.moves = 0

    def move(self, q: np.ndarray) -> np.ndarray:
        """Move the wrapped arm, recording the joint step."""
        q = np.asarray(q, dtype=float)
        if self.previous is not None:
            self.total += float(np.max(np.abs(q - self.previous)))
            self.moves += 1
        self.previous = q.copy()
        return np.asarray(self.arm.move(q))

    @property
    def mean_step_deg(self) -> float:
        """Mean joint step so far in degrees."""
        return float(np.rad2deg(self.total / max(self.moves, 1)))


def arm_factory(spec: str) -> Callable[[], Any]:
    """The factory for ``--arm``: ``chain``, ``planar``, ``urdf:ROBOT``, ``sim:ROBOT`` or
    ``module:callable``."""
    if spec.startswith("urdf:"):
        return lambda: UrdfArm(spec[5:])
    if spec.startswith("sim:"):
        return lambda: SimArm(spec[4:])
    if ":" in spec:
        module, name = spec.split(":", 1)
        return getattr(importlib.import_module(module), name)  # type: ignore[no-any-return]
    from learning_arms import make_arm

    return lambda: make_arm(spec)


def bench_one(
    arm_spec: str, method: str, seed: int, budgets: list[int], hyper: dict[str, Any] | None = None
) -> dict[str, Any]:
    """Train one method with one seed; errors (mm), seconds, joint step, sim time per budget."""
    arm = arm_factory(arm_spec)()
    try:
        dense = dense_set(arm.forward, arm.joint_ranges)
        fixed = fixed_set(arm.forward, arm.joint_ranges)
        meter = StepMeter(arm)
        run = BabblingRun(
            meter, make_method(method, arm.joint_ranges, arm.home, seed, **(hyper or {}))
        )
        out: dict[str, Any] = {
            "method": method,
            "seed": seed,
            "lines": {},
            "dense": {},
            "fixed": {},
            "seconds": {},
            "step_deg": {},
            "sim_seconds": {},
            "failures": 0,
            "error": None,
        }
        sim_start = getattr(arm, "now", None)
        start, seconds = time.perf_counter(), 0.0
        for budget in budgets:
            try:
                run.run(budget - run.samples)
            except Exception as error:  # reported in the table, not fatal
                out["error"] = f"{type(error).__name__} after {run.samples} samples: {error}"
                break
            seconds = time.perf_counter() - start
            if sim_start is not None:
                out["sim_seconds"][budget] = arm.now - sim_start
            out["dense"][budget] = float(errors_mm(run.method.predict, arm.forward, dense).mean())
            out["fixed"][budget] = float(errors_mm(run.method.predict, arm.forward, fixed).mean())
            out["seconds"][budget] = seconds
            out["lines"][budget] = run.method.lines
            out["step_deg"][budget] = meter.mean_step_deg
            start = time.perf_counter() - seconds
        out["failures"] = run.failures
        for key in ("dense", "fixed", "seconds", "lines", "step_deg", "sim_seconds"):
            if key != "sim_seconds" or sim_start is not None:
                for budget in budgets:
                    out[key].setdefault(budget, float("nan"))
        return out
    finally:
        if hasattr(arm, "close"):
            arm.close()


def _median(values: list[float]) -> float:
    """Median of the finite values; NaN if there are none."""
    finite = [v for v in values if np.isfinite(v)]
    return float(np.median(finite)) if finite else float("nan")


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark and print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--arm", default="chain")
    parser.add_argument(
        "--methods",
        nargs="+",
        default=["default", "thesis", "motor", "rolf"],
        choices=sorted(METHODS),
    )
    parser.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2])
    parser.add_argument("--samples", nargs="+", type=int, default=[10000, 100000])
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument(
        "--hyper",
        default="{}",
        help="JSON hyper-parameter overrides for every method, e.g. '{\"max_joint_step\": 0.05}'",
    )
    args = parser.parse_args(argv)
    hyper = json.loads(args.hyper)
    budgets = sorted(args.samples)
    jobs = [(args.arm, m, s, budgets, hyper) for m in args.methods for s in args.seeds]
    with ProcessPoolExecutor(args.jobs) as pool:
        results = list(pool.map(bench_one, *zip(*jobs, strict=True)))
    sim = bool(results[0]["sim_seconds"])
    print(f"arm: {args.arm}; seeds {args.seeds}; median over seeds; hyper {hyper or 'defaults'}")
    head = "".join(f" | dense@{n:>6} | fixed@{n:>6}" for n in budgets)
    sim_head = " | sim s/smp | wall ms/smp" if sim else ""
    print(f"{'method':8}{head} | step° | s/10k{sim_head} | lines@{budgets[-1]} | failed")
    for method in args.methods:
        rows = [r for r in results if r["method"] == method]
        cells = ""
        for n in budgets:
            cells += f" | {_median([r['dense'][n] for r in rows]):9.2f}mm"
            cells += f" | {_median([r['fixed'][n] for r in rows]):9.2f}mm"
        # rates over each run's last completed budget (a run may stop early on an arm error)
        done = [
            (r, max((n for n in budgets if np.isfinite(r["seconds"][n])), default=0)) for r in rows
        ]
        done = [(r, n) for r, n in done if n]
        step = _median([r["step_deg"][n] for r, n in done])
        per10k = _median([r["seconds"][n] * 1e4 / n for r, n in done])
        sim_cells = ""
        if sim:
            sim_per = _median([r["sim_seconds"][n] / n for r, n in done])
            wall_ms = _median([r["seconds"][n] * 1e3 / n for r, n in done])
            sim_cells = f" | {sim_per:9.3f} | {wall_ms:11.1f}"
        lines = _median([r["lines"][budgets[-1]] for r in rows])
        failures = sum(r["failures"] for r in rows)
        print(
            f"{method:8}{cells} | {step:5.2f} | {per10k:5.1f}{sim_cells} | {lines:.0f} | {failures}"
        )
    for r in results:
        if r["error"]:
            print(f"{r['method']} seed {r['seed']}: {r['error']}")
    print(THESIS)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
