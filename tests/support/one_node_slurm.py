"""A one-node SLURM cluster in a directory: munged, slurmctld and slurmd of this machine.

For the tests of ``sweep --cluster slurm`` and ``tools/bench_sweep_tls.py``. Needs Debian's
``slurmctld``, ``slurmd`` and ``munge`` (``apt-get install slurmctld slurmd munge``) and root
(slurmd starts the jobs). Everything (configuration, munge key and socket, state, logs) lives in
the directory; the daemons listen on free ports, so a machine's own SLURM is left alone.
:func:`one_node_slurm` yields the environment that points ``sbatch``/``squeue``/``scancel`` at
it (``SLURM_CONF``). By hand::

    python tests/support/one_node_slurm.py DIR     # prints the export line; Ctrl-C or kill stops it
"""

from __future__ import annotations

import os
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import ExitStack, contextmanager
from pathlib import Path

__all__ = ["missing", "one_node_slurm"]

DAEMONS = ("munged", "slurmctld", "slurmd", "sbatch", "squeue", "scancel", "sinfo")


def missing() -> str | None:
    """Why a one-node cluster cannot start here, or ``None`` if it can."""
    absent = [name for name in DAEMONS if shutil.which(name) is None]
    if not shutil.which("munged") and Path("/usr/sbin/munged").exists():
        absent.remove("munged")
    if absent:
        return f"{', '.join(absent)} not installed (apt-get install slurmctld slurmd munge)"
    if os.geteuid() != 0:
        return "slurmd needs root to start jobs"
    return None


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def _config(directory: Path, cpus: int) -> str:
    host = socket.gethostname().split(".")[0]
    memory_mb = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") // 2**20 // 2
    return "\n".join(
        [
            "ClusterName=onenode",
            f"SlurmctldHost={host}(127.0.0.1)",
            "SlurmUser=root",
            "AuthType=auth/munge",
            "CredType=cred/munge",
            f"AuthInfo=socket={directory / 'munge.socket'}",
            f"SlurmctldPort={_free_port()}",
            f"SlurmdPort={_free_port()}",
            f"StateSaveLocation={directory / 'state'}",
            f"SlurmdSpoolDir={directory / 'spool'}",
            f"SlurmctldPidFile={directory / 'slurmctld.pid'}",
            f"SlurmdPidFile={directory / 'slurmd.pid'}",
            f"SlurmctldLogFile={directory / 'slurmctld.log'}",
            f"SlurmdLogFile={directory / 'slurmd.log'}",
            "ProctrackType=proctrack/linuxproc",
            "TaskPlugin=task/none",
            "JobAcctGatherType=jobacct_gather/none",
            "AccountingStorageType=accounting_storage/none",
            "MpiDefault=none",
            "SchedulerType=sched/backfill",
            "SelectType=select/cons_tres",
            "SelectTypeParameters=CR_Core",
            "ReturnToService=2",
            "SlurmdTimeout=30",
            f"NodeName={host} NodeAddr=127.0.0.1 CPUs={cpus} RealMemory={memory_mb} State=UNKNOWN",
            f"PartitionName=debug Nodes={host} Default=YES MaxTime=INFINITE State=UP",
            "",
        ]
    )


def _wait_idle(env: dict[str, str], timeout_s: float, logs: Path) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        state = subprocess.run(
            ["sinfo", "--noheader", "--format=%t"], env=env, capture_output=True, text=True
        ).stdout.split()
        if state and state[0].startswith("idle"):
            return
        time.sleep(0.3)
    log = "\n".join(p.read_text()[-1500:] for p in logs.glob("slurm*.log"))
    raise RuntimeError(f"the one-node SLURM cluster did not come up in {timeout_s} s:\n{log}")


@contextmanager
def one_node_slurm(directory: Path, cpus: int | None = None) -> Iterator[dict[str, str]]:
    """Start the cluster in ``directory``; yields ``os.environ`` plus ``SLURM_CONF``."""
    directory.mkdir(parents=True, exist_ok=True)
    for sub in ("state", "spool"):
        (directory / sub).mkdir(exist_ok=True)
    key = directory / "munge.key"
    key.write_bytes(secrets.token_bytes(1024))
    key.chmod(0o400)
    conf = directory / "slurm.conf"
    conf.write_text(_config(directory, cpus or os.cpu_count() or 1))
    env = {**os.environ, "SLURM_CONF": str(conf)}
    munged = shutil.which("munged") or "/usr/sbin/munged"
    with ExitStack() as stack:
        daemons = [
            [munged, "-F", "--force", f"--key-file={key}", f"--socket={directory / 'munge.socket'}",
             f"--pid-file={directory / 'munged.pid'}", f"--log-file={directory / 'munged.log'}",
             f"--seed-file={directory / 'munged.seed'}"],
            ["slurmctld", "-D", "-i", "-f", str(conf)],
            ["slurmd", "-D", "-f", str(conf)],
        ]  # fmt: skip
        for command in daemons:
            process = subprocess.Popen(
                command, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
            )
            stack.callback(_stop, process)
            if command[0] == munged:
                _wait_for(directory / "munge.socket", 10.0)
        _wait_idle(env, 30.0, directory)
        yield env


def _wait_for(path: Path, timeout_s: float) -> None:
    deadline = time.monotonic() + timeout_s
    while not path.exists():
        if time.monotonic() > deadline:
            raise RuntimeError(f"{path} did not appear in {timeout_s} s")
        time.sleep(0.05)


def _stop(process: subprocess.Popen[bytes]) -> None:
    process.terminate()
    try:
        process.wait(10)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait()


def _interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt


if __name__ == "__main__":
    reason = missing()
    if reason:
        sys.exit(f"cannot start a one-node SLURM cluster: {reason}")
    for stop in (signal.SIGINT, signal.SIGTERM):  # also when started in the background
        signal.signal(stop, _interrupt)
    with one_node_slurm(Path(sys.argv[1]).resolve()) as environment:
        print(f"export SLURM_CONF={environment['SLURM_CONF']}", flush=True)
        try:
            while True:
                time.sleep(3600)
        except KeyboardInterrupt:
            pass
