"""``sweep --cluster slurm`` on a one-node SLURM cluster started by the test (TLS by default).

Skipped, with the reason, where Debian's slurmctld, slurmd and munge are not installed or the
tests do not run as root (slurmd starts the jobs): ``apt-get install slurmctld slurmd munge``.
"""

from __future__ import annotations

import csv
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from one_node_slurm import missing, one_node_slurm

from nicu_arm.cli import main
from nicu_arm.sweep.engines import batch_cluster
from nicu_arm.sweep.space import parse_grid
from nicu_arm.sweep.study import Setup, run_sweep

distributed = pytest.importorskip("distributed")
pytest.importorskip("dask_jobqueue")
pytest.importorskip("cryptography")
reason = missing()
pytestmark = [pytest.mark.slow, pytest.mark.skipif(reason is not None, reason=str(reason))]

GRID = "hidden=0,5;perturbation=0.1,0.233"
JOB = {"cores": 1, "memory": "1GB", "walltime": "00:10:00"}


@pytest.fixture(scope="module")
def slurm(tmp_path_factory: pytest.TempPathFactory) -> Iterator[None]:
    """SLURM_CONF names the one-node cluster for the module's sweeps (and their sbatch); the
    jobs' logs (slurm-JOB.out) go to a directory of their own."""
    with (
        one_node_slurm(tmp_path_factory.mktemp("slurm")) as environment,
        pytest.MonkeyPatch.context() as patch,
    ):
        patch.setenv("SLURM_CONF", environment["SLURM_CONF"])
        patch.chdir(tmp_path_factory.mktemp("job-logs"))
        yield


def test_a_tls_grid_on_slurm_refuses_clients_without_the_sweeps_key(
    slurm: None, tmp_path: Path
) -> None:
    setup = Setup(robot="nicu", arm="kinematic", method="thesis", samples=300, seeds=(0,),
                  test_every=100)  # fmt: skip
    with batch_cluster("slurm", 2, dict(JOB), tmp_path) as engine:
        address = engine.scheduler
        assert address is not None and address.startswith("tls://")
        assert "TLS" in engine.where and engine.dashboard is not None
        assert "http://127.0.0.1:" in engine.dashboard and "ssh -N -L" in engine.dashboard
        credentials = [p for p in tmp_path.iterdir() if p.name.startswith(".dask-tls-")]
        assert len(credentials) == 1 and credentials[0].stat().st_mode & 0o777 == 0o700
        assert all(f.stat().st_mode & 0o777 == 0o600 for f in credentials[0].iterdir())
        with pytest.raises(OSError):
            distributed.Client(address.replace("tls://", "tcp://"), timeout="3s")
        with pytest.raises(OSError, match="TLS certificate does not match"):
            distributed.Client(address, security=distributed.Security.temporary(), timeout="3s")
        summary = run_sweep(tmp_path / "study", setup, parse_grid("thesis", GRID), engine)
    assert summary.ran == 4 and not summary.failed
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".dask-tls-")]


def test_insecure_runs_on_plain_tcp_with_a_warning(
    slurm: None, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "study"
    options = [arg for key, value in JOB.items() for arg in ("--cluster-option", f"{key}={value}")]
    args = ["sweep", "--method", "thesis", "--samples", "300", "--test-every", "100", "--out",
            str(out), "--grid", GRID, "--cluster", "slurm", "--workers", "2", *options]  # fmt: skip
    assert main([*args, "--insecure"]) == 0
    printed = capsys.readouterr()
    assert "warning: --insecure: the Dask scheduler and workers use plain tcp://" in printed.err
    assert "slurm cluster at tcp://" in printed.out and "plain tcp" in printed.out
    assert len(list(csv.DictReader((out / "results.csv").open()))) == 4


def test_sigterm_cancels_the_jobs_and_removes_the_credentials(slurm: None, tmp_path: Path) -> None:
    """As when a batch system ends the job that runs ``sweep``: it stops as on Ctrl-C."""
    out = tmp_path / "study"
    options = [arg for key, value in JOB.items() for arg in ("--cluster-option", f"{key}={value}")]
    command = [sys.executable, "-m", "nicu_arm", "sweep", "--method", "thesis", "--samples",
               "20000", "--out", str(out), "--grid", GRID, "--cluster", "slurm", "--workers", "2",
               "--progress", "lines", *options]  # fmt: skip
    sweep = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    assert sweep.stdout is not None
    for line in sweep.stdout:
        if line.startswith("dashboard:"):
            break
    deadline = time.monotonic() + 60
    while not _jobs_running() and time.monotonic() < deadline:
        time.sleep(0.5)
    assert _jobs_running(), "the batch jobs did not start"
    assert [p for p in out.iterdir() if p.name.startswith(".dask-tls-")]
    sweep.send_signal(signal.SIGTERM)
    assert sweep.wait(60) == 130
    assert not [p for p in out.iterdir() if p.name.startswith(".dask-tls-")]
    deadline = time.monotonic() + 30
    while _jobs_running() and time.monotonic() < deadline:
        time.sleep(0.5)
    assert not _jobs_running()


def _jobs_running() -> bool:
    listing = subprocess.run(
        ["squeue", "--noheader", "--states=PENDING,RUNNING,CONFIGURING"],
        capture_output=True,
        text=True,
        check=True,
    )
    return bool(listing.stdout.strip())
