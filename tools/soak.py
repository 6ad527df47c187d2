"""Soak benchmark: a long babbling run on the simulator with a faulty bus, against a clean one.

Runs the learner exactly as ``nicu-arm babble --backend sim`` does (``open_session`` ->
``LearnedJoints`` -> ``BabblingRun``) for ``--samples`` samples, twice with the same seed: once on
a clean bus and once with seeded faults on every reply (default 1 % dropped, 0.1 % corrupted:
``hal.virtual.faults``). Reports for each run: the final dense- and fixed-set errors, the faults
injected and seen (bus retries, skipped samples by error), wall time, and a check of every sample
the learner trained on: the hand position it was given must agree with forward kinematics of the
joints the arm measured in the same reading (``--max-mismatch-mm``). A reply that slipped
through corrupted would show up as a mismatch. Passes when neither run crashed, no trained
sample mismatches, and the faulty run's final dense-set mean error is within ``--tolerance``
(10 %) of the clean run's.

Run from the repository root (each run takes ~5 ms per sample; ``--run clean`` and ``--run
faulty`` may go in two processes, then ``--report`` compares what they wrote):

    python -m tools.soak --samples 100000 --out soak/           # both, one after the other
    python -m tools.soak --samples 100000 --out soak/ --run clean &
    python -m tools.soak --samples 100000 --out soak/ --run faulty &
    python -m tools.soak --out soak/ --report
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from contextlib import closing
from pathlib import Path
from typing import Any

import numpy as np

from hal.virtual.faults import FaultInjector, parse_fault_spec
from nicu_arm.arm import Arm, MoveResult
from nicu_arm.backends import open_session
from nicu_arm.kinematics import Kinematics
from nicu_arm.learning import BabblingRun, make_method
from nicu_arm.learning.learned_joints import LearnedJoints
from nicu_arm.learning.run_setup import evaluator_for
from nicu_arm.learning.update_worker import worker_available
from nicu_arm.robot_config import RobotConfig, load_robot
from tools.help_text import description


class _CheckedArm(LearnedJoints):
    """LearnedJoints that checks each returned hand position against FK of the measured joints."""

    def __init__(self, arm: Arm, robot: RobotConfig) -> None:
        super().__init__(arm)
        chain = Kinematics.from_robot(robot).chain_joint_names
        names = [j.urdf_joint for j in robot.joints]
        self._chain_columns = [names.index(name) for name in chain]
        self._full = Kinematics.from_robot(robot, chain)
        self.mismatches_mm: list[float] = []
        self._last: MoveResult | None = None
        original = arm.move

        def recording(*args: Any, **kwargs: Any) -> MoveResult:
            self._last = original(*args, **kwargs)
            return self._last

        arm.move = recording  # type: ignore[method-assign]

    def move(self, q: np.ndarray) -> np.ndarray:
        self._last = None
        position = super().move(q)
        assert self._last is not None
        expected = self._full.forward(self._last.joints[self._chain_columns])
        self.mismatches_mm.append(float(np.linalg.norm(expected - position)) * 1000)
        return position


def soak(
    robot_name: str, samples: int, seed: int, method: str, faults: str | None
) -> dict[str, Any]:
    """One run; returns its figures."""
    robot = load_robot(robot_name)
    spec = None if faults is None else parse_fault_spec(faults)
    with tempfile.TemporaryDirectory() as home:
        os.environ["NICU_ARM_HOME"] = home
        with open_session(robot, f"sim:{robot.name}") as session:
            assert session.simulator is not None
            injector = None
            if spec is not None:
                injector = FaultInjector(spec)
                injector.install(session.simulator.bus)
            arm = _CheckedArm(session.arm, robot)
            run = BabblingRun(
                arm,
                make_method(method, arm.joint_ranges, arm.home, seed=seed),
                evaluator_for(robot, arm.joint_ranges),
                eval_every_lines=10**9,
                eval_every_samples=10**9,
            )
            if worker_available():  # as nicu-arm babble does
                run.method.use_update_worker()
            start = time.perf_counter()
            crashed: str | None = None
            with closing(run.method):
                try:
                    run.run(samples)
                except Exception as error:  # a soak test reports any crash
                    crashed = f"{type(error).__name__}: {error}"
                    run.evaluate()
            wall = time.perf_counter() - start
            mismatches = np.array(arm.mismatches_mm)
            return {
                "robot": robot.name,
                "method": method,
                "seed": seed,
                "faults": faults,
                "samples": run.samples,
                "moves": len(mismatches),
                "crashed": crashed,
                "wall_s": round(wall, 1),
                "ms_per_sample": round(1000 * wall / max(run.samples, 1), 2),
                "simulated_s": round(session.simulator.bus.now, 1),
                "injected": None if injector is None else dict(injector.counts),
                "seen": run.fault_counts(),
                "failures_skipped": run.failures,
                "trained_mismatch_mm": {
                    "max": round(float(mismatches.max()), 3) if len(mismatches) else None,
                    "p999": round(float(np.percentile(mismatches, 99.9)), 3)
                    if len(mismatches)
                    else None,
                },
                "mismatches_mm": mismatches.tolist(),
                "final": {k: v.__dict__ for k, v in run.last_evaluation.items()},
            }


def report(out: Path, tolerance: float, max_mismatch_mm: float) -> bool:
    """Print the comparison of ``out/clean.json`` and ``out/faulty.json``; True if it passes."""
    results = {name: json.loads((out / f"{name}.json").read_text()) for name in ("clean", "faulty")}
    ok = True
    for name, r in results.items():
        over = sum(m > max_mismatch_mm for m in r["mismatches_mm"])
        dense, fixed = r["final"]["dense"], r["final"]["fixed"]
        print(
            f"{name:>6}: {r['samples']} samples, crashed: {r['crashed'] or 'no'}, "
            f"{r['wall_s']} s wall ({r['ms_per_sample']} ms/sample), {r['simulated_s']} s sim"
        )
        print(
            f"        final dense mean {dense['mean']:.2f} mm (median {dense['median']:.2f}, "
            f"p95 {dense['p95']:.2f}), fixed mean {fixed['mean']:.2f} mm"
        )
        print(f"        injected {r['injected']}")
        print(f"        seen {r['seen']}")
        print(
            f"        trained samples whose hand position disagrees with FK of the measured "
            f"joints by > {max_mismatch_mm} mm: {over} (max {r['trained_mismatch_mm']['max']} "
            f"mm, p99.9 {r['trained_mismatch_mm']['p999']} mm)"
        )
        ok = ok and r["crashed"] is None and over == 0
    clean = results["clean"]["final"]["dense"]["mean"]
    faulty = results["faulty"]["final"]["dense"]["mean"]
    ratio = faulty / clean - 1
    within = abs(ratio) <= tolerance
    print(
        f"dense mean error: faulty {faulty:.2f} mm vs clean {clean:.2f} mm ({ratio:+.1%}; "
        f"tolerance ±{tolerance:.0%}): {'ok' if within else 'OUTSIDE'}"
    )
    ok = ok and within
    print("PASS" if ok else "FAIL")
    return ok


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=description(__doc__))
    parser.add_argument("--robot", default="nicu", help="robot name or YAML (default: nicu)")
    parser.add_argument(
        "--samples", type=int, default=100_000, help="samples of each run (default: 100000)"
    )
    parser.add_argument(
        "--seed", type=int, default=0, help="seed of both runs' method (default: 0)"
    )
    parser.add_argument("--method", default="default", help="learning method (default: default)")
    parser.add_argument(
        "--faults",
        default="drop=0.01,corrupt=0.001,seed=1",
        help="fault spec of the faulty run (default: %(default)s)",
    )
    parser.add_argument(
        "--run",
        choices=["clean", "faulty", "both"],
        default="both",
        help="which run to make in this process (default: both)",
    )
    parser.add_argument("--report", action="store_true", help="only compare what --out holds")
    parser.add_argument(
        "--out", type=Path, default=Path("soak"), help="directory of the runs (default: soak)"
    )
    parser.add_argument(
        "--tolerance",
        type=float,
        default=0.10,
        help="largest relative difference of the final dense-set errors that passes "
        "(default: 0.10)",
    )
    parser.add_argument(
        "--max-mismatch-mm",
        type=float,
        default=5.0,
        help="largest distance, mm, between a trained hand position and forward kinematics of "
        "its measured joints (default: 5)",
    )
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    if not args.report:
        for name in ("clean", "faulty") if args.run == "both" else (args.run,):
            faults = args.faults if name == "faulty" else None
            print(f"{name} run: {args.samples} samples, faults {faults}", file=sys.stderr)
            result = soak(args.robot, args.samples, args.seed, args.method, faults)
            (args.out / f"{name}.json").write_text(json.dumps(result))
            print(
                f"{name}: {result['final']['dense']['mean']:.2f} mm dense, {result['wall_s']} s",
                file=sys.stderr,
            )
    if all((args.out / f"{n}.json").is_file() for n in ("clean", "faulty")):
        return 0 if report(args.out, args.tolerance, args.max_mismatch_mm) else 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
