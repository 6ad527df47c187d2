"""The cost of TLS for ``sweep --cluster slurm``: the same grid with TLS and with plain tcp.

Usage (on a machine whose ``sbatch`` reaches a SLURM cluster, e.g. the one-node cluster of
``python tests/support/one_node_slurm.py DIR`` with its ``export SLURM_CONF=...``)::

    python -m tools.bench_sweep_tls [--repeats 3] [--workers 2] [--samples 3000] [--grid SPEC]

Runs alternately with TLS (the default, credentials made per sweep) and ``--insecure``, each in
a fresh study directory, and prints per run the wall time from asking for the cluster to the
last result (s) and the grid's own time once the cluster was asked for (s), then the medians
and the TLS/tcp ratio. On each TLS run it also checks that a plain ``distributed.Client`` on
``tcp://`` and a TLS client with another key cannot connect to the sweep's scheduler.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

import distributed
import optuna

from nicu_arm.sweep.engines import batch_cluster
from nicu_arm.sweep.space import parse_grid
from nicu_arm.sweep.study import Setup, run_sweep
from tools.help_text import description

GRID = "hidden=0,5,10,20;perturbation=0.1,0.233"


def _refused(address: str, security: distributed.Security | None) -> str:
    """``refused (...)`` if a client cannot connect to ``address``, else ``CONNECTED``."""
    try:
        distributed.Client(address, security=security, timeout="3s").close()
    except OSError as error:
        return f"refused ({type(error).__name__})"
    return "CONNECTED"


def one_run(tls: bool, args: argparse.Namespace, directory: Path) -> tuple[float, float]:
    """Wall time of the whole sweep and of its grid (s)."""
    setup = Setup("nicu", "kinematic", "thesis", args.samples, (0,))
    job = {"cores": 1, "memory": "1GB", "walltime": "00:30:00"}
    start = time.perf_counter()
    with batch_cluster("slurm", args.workers, job, directory, insecure=not tls) as engine:
        asked = time.perf_counter()
        summary = run_sweep(directory / "study", setup, parse_grid("thesis", args.grid), engine)
        end = time.perf_counter()
        if tls:
            assert engine.scheduler is not None
            plain = _refused(engine.scheduler.replace("tls://", "tcp://"), None)
            other = _refused(engine.scheduler, distributed.Security.temporary())
            print(f"  {engine.scheduler}: plain tcp client {plain}, TLS client, other key {other}")
    assert summary.ran == len(parse_grid("thesis", args.grid).points()) and not summary.failed
    return end - start, end - asked


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=description(__doc__))
    parser.add_argument(
        "--repeats",
        type=int,
        default=3,
        help="TLS and tcp sweeps, one of each a repeat (default: 3)",
    )
    parser.add_argument("--workers", type=int, default=2, help="batch jobs, 1 core each")
    parser.add_argument(
        "--samples", type=int, default=3000, help="samples of each trial's run (default: 3000)"
    )
    parser.add_argument(
        "--grid", default=GRID, help="the thesis method's grid swept (default: %(default)s)"
    )
    args = parser.parse_args(argv)
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    walls: dict[bool, list[float]] = {True: [], False: []}
    grids: dict[bool, list[float]] = {True: [], False: []}
    print(f"grid {args.grid!r}, {args.samples} samples, {args.workers} job(s) of 1 core")
    for repeat in range(args.repeats):
        for tls in (True, False):
            with tempfile.TemporaryDirectory(dir=Path.cwd()) as directory:
                wall, grid = one_run(tls, args, Path(directory))
            walls[tls].append(wall)
            grids[tls].append(grid)
            name = "TLS" if tls else "tcp"
            print(f"run {repeat + 1} {name}: sweep {wall:.1f} s, grid {grid:.1f} s", flush=True)
    for label, times in (("sweep", walls), ("grid", grids)):
        tls_s, tcp_s = statistics.median(times[True]), statistics.median(times[False])
        print(f"median {label}: TLS {tls_s:.1f} s, tcp {tcp_s:.1f} s, ratio {tls_s / tcp_s:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
