"""Benchmark the learning methods: dense-set error at sample budgets, wall time, vs the thesis.

Usage::

    python tools/bench_learning.py --arm chain --methods default thesis motor rolf \
        --seeds 0 1 2 --samples 10000 100000 --jobs 2

    python tools/bench_learning.py --arm sim:nicu --methods default thesis \
        --seeds 0 --samples 1000 3000 --jobs 2

    python tools/bench_learning.py --arm urdf:suralp --methods thesis --seeds 0 1 2 \
        --samples 50000 --hyper '{"hidden": [40, 40], "learning_rate": 0.7}'

``--arm`` is ``chain`` (the NICU-like kinematic chain of
:mod:`nicu_arm.learning.kinematic_arms`), ``planar`` (Rolf's 5-DOF planar arm), ``urdf:ROBOT``
(URDF forward kinematics of a shipped robot config, e.g. ``urdf:nicu``, learn joints and their
limits), ``sim:ROBOT`` (the real simulator: PyBullet
arm behind the virtual Dynamixel bus, through the full ``Arm`` stack, in a temporary
``NICU_ARM_HOME``; ~5-10 ms per sample, so 10,000 samples take 1-2 min), or
``module:factory``: a callable returning an object with the ``BabblingArm`` attributes
(``joint_ranges``, ``home``, ``move``) and a ground-truth ``forward(q_batch) -> (N, 3)`` used
only to build and score the test sets.

Columns: errors are the mean over the dense set (1,000 goals from uniform joint samples), over
the thesis-style fixed set and over a seen set (110 positions drawn from those the run reached,
as in the thesis), median over seeds, in mm. On ``urdf:`` and ``sim:`` arms the sets are the
project's own, :func:`nicu_arm.learning.run_setup.evaluator_for`: the fixed set's spacing and size
come from the robot config's ``evaluation`` section (NICU: points ≥ 10 cm apart, up to 110; SURALP:
≥ 16 cm, up to 60); elsewhere the fixed set is ≥ 10 cm, up to 110. The header gives the number
of points actually found (the URDF workspaces hold fewer: NICU 34, SURALP 41). ``step°`` is the
mean joint step, the mean over samples of ``max_j |q_t − q_{t−1}|`` in degrees (a proxy for
motion time; thesis-like methods make a few degrees). ``s/10k`` is wall time per 10,000 samples
(learner plus arm). On ``sim:`` arms also ``sim s/smp`` (simulated seconds of arm motion per
sample, the bus clock) and ``wall ms/smp``. The thesis' figures for the same robot are printed
in each table's header; ``--per-seed`` also prints every seed's numbers.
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
sys.path[:0] = [str(ROOT)]

from nicu_arm.learning.babbling_run import BabblingRun  # noqa: E402
from nicu_arm.learning.evaluation import errors_mm  # noqa: E402
from nicu_arm.learning.goal_sets import dense_set, fixed_set, seen_set  # noqa: E402
from nicu_arm.learning.kinematic_arms import make_arm  # noqa: E402
from nicu_arm.learning.methods import METHODS, make_method  # noqa: E402
from tools.help_text import description  # noqa: E402

# The seed thesis' figures (Mahboob 2015), keyed by robot name (the part after ``urdf:``/``sim:``).
THESIS: dict[str, list[str]] = {
    "nicu": [
        "thesis, NICU in V-REP, 10 hidden, LR 0.717, E 0.233 (4.3): fixed set 24.7 mm, seen set "
        "18.0 mm after 100,000 lines (~200,000 samples); near the chest 18.8 / 17.3 mm",
        "thesis, NICU: mean of per-test errors over 50,000 iterations 46.8 mm (table 4.2); "
        "single-layer perceptron plateau ~60 mm after ~4,000 lines; Rolf-like parameters "
        "(LR 0.1, E 0.1) 74-230 mm (tables C.1-C.8)",
        "thesis, NICU: ~7 samples/s in V-REP (50,000 iterations ~ 2 h), i.e. ~1,430 s per "
        "10,000 samples",
    ],
    "suralp": [
        "thesis, SURALP in V-REP, 2 hidden layers x 40, LR 0.7, E 0.233 (5.3): fixed set 28 mm "
        "(60 points >= 16 cm apart), seen set 19 mm",
    ],
}
SEEN_COUNT = 110
SEEN_SEED = 777


class SimArm:
    """The real simulator through the full stack; ``close()`` ends the session.

    ``now`` is the simulated time in seconds (the virtual bus clock). ``forward`` is the URDF
    ground truth of :func:`nicu_arm.learning.run_setup.ground_truth` (for the test sets only).
    """

    def __init__(self, robot_name: str) -> None:
        import contextlib
        import os
        import tempfile

        from nicu_arm.backends import open_session
        from nicu_arm.learning.learned_joints import LearnedJoints
        from nicu_arm.learning.run_setup import ground_truth
        from nicu_arm.robot_config import load_robot

        os.environ["NICU_ARM_HOME"] = tempfile.mkdtemp(prefix="bench-learning-")
        robot = load_robot(robot_name)
        self.robot = robot
        self._stack = contextlib.ExitStack()
        self.session = self._stack.enter_context(open_session(robot, f"sim:{robot.name}"))
        self._arm = LearnedJoints(self.session.arm)
        self.joint_ranges = self._arm.joint_ranges
        self.home = self._arm.home
        self.forward = ground_truth(robot)

    @property
    def now(self) -> float:
        """Simulated seconds so far."""
        assert self.session.simulator is not None
        return float(self.session.simulator.bus.now)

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
    if spec.startswith("sim:"):
        return lambda: SimArm(spec[4:])
    if ":" in spec and not spec.startswith("urdf:"):
        module, name = spec.split(":", 1)
        return getattr(importlib.import_module(module), name)  # type: ignore[no-any-return]
    return lambda: make_arm(spec)


def goal_sets(arm: Any) -> tuple[np.ndarray, np.ndarray]:
    """The dense and fixed sets: the project's own (``evaluator_for``) for robot-config arms."""
    robot = getattr(arm, "robot", None)
    if robot is None:
        return dense_set(arm.forward, arm.joint_ranges), fixed_set(arm.forward, arm.joint_ranges)
    from nicu_arm.learning.run_setup import evaluator_for

    sets = evaluator_for(robot, arm.joint_ranges).sets
    return sets["dense"], sets["fixed"]


def bench_one(
    arm_spec: str, method: str, seed: int, budgets: list[int], hyper: dict[str, Any] | None = None
) -> dict[str, Any]:
    """Train one method with one seed; errors (mm), seconds, joint step, sim time per budget."""
    arm = arm_factory(arm_spec)()
    try:
        dense, fixed = goal_sets(arm)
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
            "seen": {},
            "fixed_points": len(fixed),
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
            reached = run.reached.positions[: run.reached.size]
            seen = seen_set(reached, np.random.default_rng(SEEN_SEED + seed), SEEN_COUNT)
            out["seen"][budget] = float(errors_mm(run.method.predict, arm.forward, seen).mean())
            out["seconds"][budget] = seconds
            out["lines"][budget] = run.method.lines
            out["step_deg"][budget] = meter.mean_step_deg
            start = time.perf_counter() - seconds
        out["failures"] = run.failures
        for key in ("dense", "fixed", "seen", "seconds", "lines", "step_deg", "sim_seconds"):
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


def print_table(
    arm: str,
    methods: list[str],
    seeds: list[int],
    budgets: list[int],
    hyper: dict[str, Any],
    results: list[dict[str, Any]],
    per_seed: bool = False,
) -> None:
    """Print the header (arm, seeds, sets, thesis figures) and one row per method."""
    robot = arm.split(":", 1)[1] if arm.startswith(("urdf:", "sim:")) else None
    points = sorted({r["fixed_points"] for r in results})
    print(
        f"== arm {arm}; {len(seeds)} seed(s) {seeds}, median over seeds; "
        f"hyper {hyper or 'defaults'}; fixed set {'/'.join(map(str, points))} points"
    )
    for line in THESIS.get(robot or "", ["thesis: no figure for this arm"]):
        print(f"   {line}")
    sim = bool(results[0]["sim_seconds"])
    head = "".join(f" | dense@{n:>6} | fixed@{n:>6} | seen@{n:>6}" for n in budgets)
    sim_head = " | sim s/smp | wall ms/smp" if sim else ""
    print(f"{'method':8}{head} | step° | s/10k{sim_head} | lines@{budgets[-1]} | failed")
    for method in methods:
        rows = [r for r in results if r["method"] == method]
        cells = ""
        for n in budgets:
            for key in ("dense", "fixed", "seen"):
                width = 9 if key != "seen" else 8
                cells += f" | {_median([r[key][n] for r in rows]):{width}.2f}mm"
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
    if per_seed:
        for r in results:
            cells = "; ".join(
                f"{n}: dense {r['dense'][n]:.2f} fixed {r['fixed'][n]:.2f} "
                f"seen {r['seen'][n]:.2f} mm, {r['seconds'][n]:.1f} s, {r['lines'][n]:.0f} lines"
                for n in budgets
            )
            print(f"   {r['method']} seed {r['seed']}: {cells}")
    for r in results:
        if r["error"]:
            print(f"{r['method']} seed {r['seed']}: {r['error']}")


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark and print the table."""
    parser = argparse.ArgumentParser(description=description(__doc__))
    parser.add_argument(
        "--arm",
        default="chain",
        help="the arm learned: chain (a NICU-like kinematic chain), planar (Rolf's 5-DOF planar "
        "arm), urdf:ROBOT (a robot's URDF kinematics), sim:ROBOT (the simulator through the "
        "protocol) or module:factory (default: chain)",
    )
    parser.add_argument(
        "--methods",
        nargs="+",
        default=["default", "thesis", "motor", "rolf"],
        choices=sorted(METHODS),
        help="methods to run (default: all four)",
    )
    parser.add_argument(
        "--seeds", nargs="+", type=int, default=[0, 1, 2], help="one run per seed (default: 0 1 2)"
    )
    parser.add_argument(
        "--samples",
        nargs="+",
        type=int,
        default=[10000, 100000],
        help="sample budgets at which the errors are reported (default: 10000 100000)",
    )
    parser.add_argument(
        "--jobs", type=int, default=2, help="runs in parallel processes (default: 2)"
    )
    parser.add_argument(
        "--hyper",
        default="{}",
        help="JSON hyper-parameter overrides for every method, e.g. '{\"max_joint_step\": 0.05}'",
    )
    parser.add_argument(
        "--per-seed", action="store_true", help="also print every seed's errors and times"
    )
    args = parser.parse_args(argv)
    hyper = json.loads(args.hyper)
    budgets = sorted(args.samples)
    jobs = [(args.arm, m, s, budgets, hyper) for m in args.methods for s in args.seeds]
    with ProcessPoolExecutor(args.jobs) as pool:
        results = list(pool.map(bench_one, *zip(*jobs, strict=True)))
    print_table(args.arm, args.methods, args.seeds, budgets, hyper, results, args.per_seed)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
