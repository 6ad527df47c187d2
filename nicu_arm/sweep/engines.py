"""Where a sweep's runs execute: local processes, an existing Dask cluster, or a batch cluster.

Each engine is a :class:`concurrent.futures.Executor` plus the number of runs worth keeping in
flight; the study loop (:mod:`nicu_arm.sweep.study`) is the same for all of them.

* :func:`local` — a pool of ``workers`` local processes (``spawn``: every worker starts clean).
* :func:`dask_scheduler` — the workers of a running ``distributed`` scheduler at ``address``
  (``tls://host:8786`` with the client's credentials); they must have ``nicu-arm`` installed.
* :func:`batch_cluster` — starts a SLURM or PBS cluster through ``dask-jobqueue``; ``options``
  go to ``SLURMCluster``/``PBSCluster`` (``cores``, ``memory``, ``queue``, ``walltime``,
  ``account``, ...), then ``workers`` jobs are requested. Scheduler and workers speak TLS with
  credentials made for this sweep (:mod:`nicu_arm.sweep.security`) unless ``insecure``.

The local pool talks to its processes through pipes and opens no network port. Every
dashboard listens on 127.0.0.1 only.

The Dask engines need the optional extra: ``pip install "nicu-arm[cluster]"``.
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Iterator
from concurrent.futures import Executor, ProcessPoolExecutor
from contextlib import ExitStack, contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any
from urllib.parse import urlsplit

from nicu_arm.errors import EngineError
from nicu_arm.sweep.security import DASHBOARD_HOST, dashboard_hint, fresh_credentials

__all__ = ["CLUSTERS", "Engine", "batch_cluster", "dask_scheduler", "local"]

CLUSTERS = ("slurm", "pbs")
DASHBOARD_PORT = 8787
"""The batch cluster's dashboard port on 127.0.0.1 (Dask takes a free one when it is busy)."""


@dataclass(frozen=True)
class Engine:
    """An executor for :func:`nicu_arm.sweep.trial.run_job` and its useful parallelism;
    ``dashboard`` says where the engine's dashboard is and ``scheduler`` is the Dask
    scheduler's address, if it has them."""

    executor: Executor
    slots: int
    where: str
    dashboard: str | None = None
    scheduler: str | None = None


@contextmanager
def local(workers: int) -> Iterator[Engine]:
    """``workers`` local processes."""
    if workers < 1:
        raise EngineError(f"--workers must be at least 1, got {workers}")
    context = multiprocessing.get_context("spawn")
    pool = ProcessPoolExecutor(workers, mp_context=context)
    try:
        yield Engine(pool, workers, f"{workers} local worker process(es)")
    except BaseException:  # interrupted or failed: do not wait for the runs in flight
        pool.shutdown(wait=False, cancel_futures=True)
        for process in list((getattr(pool, "_processes", None) or {}).values()):
            process.terminate()
        raise
    pool.shutdown()


def _distributed() -> Any:
    try:
        import distributed
    except ImportError:
        raise EngineError(
            'Dask is not installed: pip install "nicu-arm[cluster]" (dask, distributed, '
            "dask-jobqueue)"
        ) from None
    return distributed


def _threads(client: Any) -> int:
    return max(1, int(sum(client.nthreads().values())))


@contextmanager
def dask_scheduler(address: str, security: Any = None, timeout_s: float = 30.0) -> Iterator[Engine]:
    """The workers of the Dask scheduler at ``address``, reached with ``security`` (a
    ``distributed.Security``, see :func:`nicu_arm.sweep.security.client_security`)."""
    distributed = _distributed()
    try:
        client = distributed.Client(address, security=security, timeout=timeout_s)
    except (OSError, TimeoutError) as error:
        raise EngineError(f"cannot reach the Dask scheduler at {address}: {error}") from None
    with client:
        slots = _threads(client)
        where = f"Dask scheduler {address} ({slots} threads)"
        yield Engine(client.get_executor(), slots, where, scheduler=address)


def parse_options(pairs: list[str]) -> dict[str, Any]:
    """``KEY=VALUE`` strings → a dict; integers and floats become numbers."""
    options: dict[str, Any] = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep or not key:
            raise EngineError(f"--cluster-option {pair!r} is not KEY=VALUE")
        number: Any = value
        for kind in (int, float):
            try:
                number = kind(value)
                break
            except ValueError:
                continue
        options[key] = number
    return options


def _dashboard_port(cluster: Any) -> int | None:
    link = getattr(cluster, "dashboard_link", None)
    return urlsplit(link).port if link else None


@contextmanager
def batch_cluster(
    kind: str,
    workers: int,
    options: dict[str, Any],
    credentials_in: Path,
    insecure: bool = False,
) -> Iterator[Engine]:
    """A ``dask-jobqueue`` cluster of ``kind`` (``slurm`` or ``pbs``) with ``workers`` jobs.

    Unless ``insecure``, scheduler and workers speak ``tls://`` with fresh credentials kept in
    a new 0700 directory in ``credentials_in`` (or in the option ``shared_temp_directory``), a
    directory the batch jobs' nodes must see.
    """
    if kind not in CLUSTERS:
        raise EngineError(f"unknown cluster {kind!r}; choose one of {CLUSTERS}")
    distributed = _distributed()
    try:
        import dask_jobqueue
    except ImportError:
        raise EngineError(
            'dask-jobqueue is not installed: pip install "nicu-arm[cluster]"'
        ) from None
    cls = getattr(dask_jobqueue, "SLURMCluster" if kind == "slurm" else "PBSCluster")
    options = dict(options)
    parent = Path(options.pop("shared_temp_directory", credentials_in)).expanduser()
    import dask

    configured: Any = dask.config.get  # the user's jobqueue.KIND.* settings are kept
    options["scheduler_options"] = {
        **(configured(f"jobqueue.{kind}.scheduler-options", None) or {}),
        "dashboard_address": f"{DASHBOARD_HOST}:{DASHBOARD_PORT}",
    }
    options["worker_extra_args"] = [
        *(configured(f"jobqueue.{kind}.worker-extra-args", None) or []),
        *("--dashboard-address", f"{DASHBOARD_HOST}:0"),
    ]
    with ExitStack() as stack:
        if insecure:
            options["protocol"] = "tcp://"
        else:
            security = stack.enter_context(fresh_credentials(parent))
            options.update(protocol="tls://", security=security)
        try:
            cluster: Any = stack.enter_context(cls(**options))
        except (TypeError, ValueError) as error:
            raise EngineError(f"cannot set up the {kind} cluster: {error}") from None
        cluster.scale(jobs=workers)
        client = stack.enter_context(distributed.Client(cluster))
        slots = max(workers * int(options.get("cores", 1)), _threads(client))
        port = _dashboard_port(cluster)
        protocol = "plain tcp" if insecure else "TLS"
        address = cluster.scheduler_address
        yield Engine(
            client.get_executor(),
            slots,
            f"{kind} cluster at {address}, {workers} job(s), {protocol}",
            dashboard_hint(port) if port else None,
            address,
        )
