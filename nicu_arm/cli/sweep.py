"""``nicu-arm sweep``: a resumable hyper-parameter study of a learning method (Optuna)."""

from __future__ import annotations

import argparse
import os
import sys
from contextlib import AbstractContextManager
from pathlib import Path
from typing import TYPE_CHECKING

from nicu_arm.cli.options import DEFAULT_ROBOT, add_robot_argument
from nicu_arm.cli.progress import ProgressReporter, add_progress_argument
from nicu_arm.errors import SpaceError, UsageError
from nicu_arm.learning.methods import METHODS
from nicu_arm.robot_config import load_robot
from nicu_arm.sweep import engines
from nicu_arm.sweep.choices import OBJECTIVES, SAMPLERS
from nicu_arm.sweep.trial import ARMS

if TYPE_CHECKING:
    from nicu_arm.sweep.space import Space
    from nicu_arm.sweep.study import TrialRecord

__all__ = ["register", "run"]

DEFAULT_SAMPLES = 10000


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = subparsers.add_parser(
        "sweep",
        help="hyper-parameter study of a method: a grid or an Optuna search, resumable",
        description=(
            "Train a method once per trial and seed over a grid (--grid) or ranges (--space "
            "with --trials) of its hyper-parameters, on local processes or a Dask cluster. "
            "Errors are in mm (goal to where the network's joints put the hand). The study is "
            "kept in DIR/study.journal: run the same command again to continue a killed sweep. "
            "Writes DIR/results.csv, DIR/heatmap.png and DIR/best.yaml (for babble --hyper)."
        ),
    )
    add_robot_argument(parser)
    parser.add_argument(
        "--method",
        choices=sorted(METHODS),
        default="default",
        help="the method whose hyper-parameters are swept (default: default)",
    )
    parser.add_argument(
        "--samples",
        type=int,
        default=DEFAULT_SAMPLES,
        help=f"movements per run (default: {DEFAULT_SAMPLES})",
    )
    parser.add_argument(
        "--seeds", type=int, nargs="+", default=[0], help="seeds of every trial (default: 0)"
    )
    parser.add_argument("--out", type=Path, required=True, metavar="DIR", help="study directory")
    space = parser.add_mutually_exclusive_group(required=True)
    space.add_argument(
        "--grid",
        metavar="SPEC",
        help='every combination, e.g. "hidden=0,5,10;learning_rate=0.1,0.717;perturbation=0.233"'
        " (hidden: nodes of one layer, or sizes like 40x40)",
    )
    space.add_argument(
        "--space",
        metavar="SPEC",
        help='ranges for --trials, e.g. "learning_rate=0.01:1:log;perturbation=0.02:0.35;'
        'hidden=0:160:int"',
    )
    parser.add_argument("--trials", type=int, help="complete trials wanted in all (--space)")
    parser.add_argument("--sampler", choices=SAMPLERS, default="tpe", help="(--space; default tpe)")
    parser.add_argument(
        "--objective",
        choices=list(OBJECTIVES),
        default="mean-over-tests",
        help="final: fixed-set error at the end; mean-over-tests: its mean over the tests after "
        "the first fifth (the thesis' measure; default); dense: dense-set error at the end",
    )
    parser.add_argument(
        "--test-every",
        type=int,
        default=0,
        metavar="N",
        help="samples between tests (default: samples/25, 2,000 of 50,000 as in the thesis)",
    )
    arm = parser.add_mutually_exclusive_group()
    arm.add_argument(
        "--arm",
        choices=ARMS,
        default="kinematic",
        help="kinematic: the robot's URDF forward kinematics (default, fast); sim: the simulator",
    )
    arm.add_argument(
        "--backend",
        choices=["sim"],
        help="--backend sim: the full simulator behind the virtual bus (same as --arm sim)",
    )
    parser.add_argument(
        "--workers",
        type=int,
        default=os.cpu_count() or 1,
        help="local worker processes, or jobs with --cluster (default: the core count)",
    )
    where = parser.add_mutually_exclusive_group()
    where.add_argument(
        "--dask-scheduler", metavar="ADDRESS", help="run on a Dask cluster, e.g. tcp://host:8786"
    )
    where.add_argument(
        "--cluster", choices=engines.CLUSTERS, help="start a Dask cluster through dask-jobqueue"
    )
    parser.add_argument(
        "--cluster-option",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="for --cluster, once per option: cores=4, memory=8GB, walltime=02:00:00, "
        "queue=normal, account=NAME (passed to dask-jobqueue)",
    )
    add_progress_argument(parser)
    parser.set_defaults(run=run)


def _engine(args: argparse.Namespace) -> AbstractContextManager[engines.Engine]:
    if args.cluster_option and not args.cluster:
        raise UsageError("--cluster-option needs --cluster slurm|pbs")
    if args.dask_scheduler:
        return engines.dask_scheduler(args.dask_scheduler)
    if args.cluster:
        options = engines.parse_options(args.cluster_option)
        return engines.batch_cluster(args.cluster, args.workers, options)
    return engines.local(args.workers)


def _space(args: argparse.Namespace) -> Space:
    from nicu_arm.sweep.space import parse_grid, parse_ranges

    if args.grid is not None:
        if args.trials is not None:
            raise SpaceError("--trials is for --space; a grid runs every combination")
        return parse_grid(args.method, args.grid)
    return parse_ranges(args.method, args.space)


def _describe(record: TrialRecord) -> str:
    params = " ".join(f"{k}={v}" for k, v in record.params.items())
    if record.error:
        return f"{params}: failed ({record.error})"
    wall = sum(r["wall_s"] for r in record.results)
    return f"{params}: {record.value:.1f} mm ({wall:.0f} s)"


def run(args: argparse.Namespace) -> int:
    import optuna  # (about 0.07 s to load: only when sweeping)

    from nicu_arm.sweep.outputs import BEST_FILE
    from nicu_arm.sweep.space import Grid
    from nicu_arm.sweep.study import Setup, check_directory, run_sweep

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    space = _space(args)  # a SpaceError is a usage error: exit 2
    robot_name = args.robot or DEFAULT_ROBOT
    robot = load_robot(robot_name)
    setup = Setup(
        robot=robot_name,
        arm="sim" if args.backend else args.arm,
        method=args.method,
        samples=args.samples,
        seeds=tuple(args.seeds),
        objective=args.objective,
        test_every=args.test_every,
    )
    out: Path = args.out
    check_directory(out, setup, space)
    with _engine(args) as engine:
        total = len(space.points()) if isinstance(space, Grid) else int(args.trials or 0)
        trials = "grid points" if isinstance(space, Grid) else f"trials ({args.sampler})"
        print(
            f"sweep {args.method} on {robot.name} ({setup.arm}): {total} {trials} x "
            f"{len(setup.seeds)} seed(s) x {setup.samples} samples; {engine.where}; study in {out}",
            flush=True,
        )
        with ProgressReporter(
            args.progress, total, description="sweep", unit="trial", interval_s=0.0
        ) as bar:

            def report(done: int, total: int, record: TrialRecord) -> None:
                bar.update(done, f"#{record.number} {_describe(record)}")

            try:
                summary = run_sweep(
                    out,
                    setup,
                    space,
                    engine,
                    trials=args.trials,
                    sampler=args.sampler,
                    progress=report,
                )
            except KeyboardInterrupt:
                print(
                    f"interrupted: completed trials are kept in {out}; run the same command to "
                    "continue",
                    file=sys.stderr,
                )
                return 130
    print(f"{summary.ran} trial(s) run now, {summary.already_done} already complete")
    for record in summary.failed:
        print(f"failed: #{record.number} {_describe(record)}")
    assert summary.best is not None
    print(f"best: #{summary.best.number} {_describe(summary.best)}")
    print(f"results.csv, heatmap.png, {BEST_FILE} in {out}")
    print(
        f"next: nicu-arm babble --robot {robot_name} --method {args.method} "
        f"--hyper {out / BEST_FILE}"
    )
    return 0
