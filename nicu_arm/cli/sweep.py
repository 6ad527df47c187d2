"""``nicu-arm sweep``: a resumable hyper-parameter study of a learning method (Optuna)."""

from __future__ import annotations

import argparse
import os
import signal
import sys
from collections.abc import Iterator
from contextlib import AbstractContextManager, contextmanager
from pathlib import Path
from types import FrameType
from typing import TYPE_CHECKING

from nicu_arm.cli.options import DEFAULT_ROBOT, add_robot_argument
from nicu_arm.cli.progress import ProgressReporter, add_progress_argument
from nicu_arm.errors import SpaceError, UsageError
from nicu_arm.extras import require_extra
from nicu_arm.learning.methods import METHODS
from nicu_arm.robot_config import load_robot
from nicu_arm.sweep import engines
from nicu_arm.sweep.choices import BACKENDS, DEFAULT_BACKEND, OBJECTIVES, SAMPLERS
from nicu_arm.sweep.security import INSECURE_WARNING

if TYPE_CHECKING:
    from nicu_arm.sweep.space import Space
    from nicu_arm.sweep.study import TrialRecord

__all__ = ["add_tls_arguments", "register", "run", "scheduler_engine"]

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
        "--seed",
        type=int,
        nargs="+",
        metavar="SEED",
        help="random seed(s): every trial trains once per seed (default: 0)",
    )
    parser.add_argument("--seeds", type=int, nargs="+", help=argparse.SUPPRESS)  # deprecated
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
    parser.add_argument(
        "--backend",
        choices=BACKENDS,
        help="what the runs move: kinematic, the robot's URDF forward kinematics (the default; "
        "thousands of samples/s); sim, the in-process simulator behind the virtual bus",
    )
    parser.add_argument("--arm", choices=BACKENDS, help=argparse.SUPPRESS)  # deprecated
    parser.add_argument(
        "--workers",
        type=int,
        default=os.cpu_count() or 1,
        help="local worker processes, or jobs with --cluster (default: the core count)",
    )
    where = parser.add_mutually_exclusive_group()
    where.add_argument(
        "--dask-scheduler",
        metavar="ADDRESS",
        help="run on a running Dask scheduler, e.g. tls://host:8786 (with --tls-ca-file, "
        "--tls-cert, --tls-key)",
    )
    where.add_argument(
        "--cluster",
        choices=engines.CLUSTERS,
        help="start a Dask cluster through dask-jobqueue: TLS with credentials made for this "
        "sweep, kept in a directory only you can read in DIR (or --cluster-option "
        "shared_temp_directory=PATH) that the batch jobs' nodes must see",
    )
    parser.add_argument(
        "--cluster-option",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="for --cluster, once per option: cores=4, memory=8GB, walltime=02:00:00, "
        "queue=normal, account=NAME (passed to dask-jobqueue)",
    )
    add_tls_arguments(parser)
    add_progress_argument(parser)
    parser.set_defaults(run=run)


def add_tls_arguments(parser: argparse.ArgumentParser) -> None:
    """``--tls-ca-file``, ``--tls-cert``, ``--tls-key`` and ``--insecure`` (Dask engines)."""
    tls = parser.add_argument_group("TLS for --dask-scheduler tls://HOST:PORT")
    tls.add_argument("--tls-ca-file", type=Path, metavar="FILE", help="the cluster's CA (PEM)")
    tls.add_argument("--tls-cert", type=Path, metavar="FILE", help="this client's certificate")
    tls.add_argument("--tls-key", type=Path, metavar="FILE", help="its private key (mode 0600)")
    parser.add_argument(
        "--insecure",
        action="store_true",
        help="plain tcp:// without credentials for --cluster or --dask-scheduler: anyone who "
        "can reach the scheduler can run code as you",
    )


def scheduler_engine(args: argparse.Namespace) -> AbstractContextManager[engines.Engine]:
    """The engine of ``--dask-scheduler`` with the options of :func:`add_tls_arguments`."""
    from nicu_arm.sweep.security import client_security

    security = client_security(
        args.dask_scheduler, args.tls_ca_file, args.tls_cert, args.tls_key, args.insecure
    )
    return engines.dask_scheduler(args.dask_scheduler, security)


def _engine(args: argparse.Namespace) -> AbstractContextManager[engines.Engine]:
    if args.cluster_option and not args.cluster:
        raise UsageError("--cluster-option needs --cluster slurm|pbs")
    tls_files = [args.tls_ca_file, args.tls_cert, args.tls_key]
    if any(f is not None for f in tls_files) and not args.dask_scheduler:
        raise UsageError("--tls-ca-file, --tls-cert and --tls-key are for --dask-scheduler tls://")
    if args.insecure and not (args.dask_scheduler or args.cluster):
        raise UsageError(
            "--insecure is for --dask-scheduler or --cluster; local workers use no network"
        )
    if args.dask_scheduler:
        return scheduler_engine(args)
    if args.cluster:
        options = engines.parse_options(args.cluster_option)
        return engines.batch_cluster(
            args.cluster, args.workers, options, args.out, insecure=args.insecure
        )
    return engines.local(args.workers)


def _deprecated(old: str, new: str) -> None:
    print(f"warning: {old} is deprecated and will be removed; use {new}", file=sys.stderr)


def _seeds_and_backend(args: argparse.Namespace) -> tuple[tuple[int, ...], str]:
    """``--seed``/``--backend``, from the deprecated ``--seeds``/``--arm`` when given."""
    if args.seeds is not None:
        if args.seed is not None:
            raise UsageError("--seeds is the old spelling of --seed: give only --seed")
        _deprecated("--seeds", "--seed (the same list)")
    if args.arm is not None:
        if args.backend is not None and args.backend != args.arm:
            raise UsageError("--arm is the old spelling of --backend: give only --backend")
        _deprecated("--arm", f"--backend {args.arm}")
    seeds = args.seed or args.seeds or [0]
    return tuple(seeds), args.backend or args.arm or DEFAULT_BACKEND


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


def _interrupt(signum: int, frame: FrameType | None) -> None:
    raise KeyboardInterrupt


@contextmanager
def _sigterm_interrupts() -> Iterator[None]:
    """SIGTERM (a batch system's end of a job, ``kill``) stops the sweep as Ctrl-C does: the
    runs in flight are dropped, batch jobs cancelled, the credentials removed."""
    previous = signal.signal(signal.SIGTERM, _interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def run(args: argparse.Namespace) -> int:
    """Run the sweep the options describe (see :func:`register`)."""
    with _sigterm_interrupts():
        return _run(args)


def _run(args: argparse.Namespace) -> int:
    require_extra("sweep", "sweep")
    import optuna  # (about 0.07 s to load: only when sweeping)

    from nicu_arm.sweep.outputs import BEST_FILE
    from nicu_arm.sweep.space import Grid
    from nicu_arm.sweep.study import Setup, check_directory, run_sweep

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    space = _space(args)  # a SpaceError is a usage error: exit 2
    robot_name = args.robot or DEFAULT_ROBOT
    robot = load_robot(robot_name)
    seeds, backend = _seeds_and_backend(args)
    if args.insecure:
        print(INSECURE_WARNING, file=sys.stderr)
    setup = Setup(
        robot=robot_name,
        arm=backend,
        method=args.method,
        samples=args.samples,
        seeds=seeds,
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
        if engine.dashboard:
            print(engine.dashboard, flush=True)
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
