"""A sweep: an Optuna study over a search space, kept in a journal file, run on any engine.

``run_sweep(directory, setup, space, engine)`` runs every trial that is not complete yet and
returns a :class:`SweepSummary`. A trial is one point of the space; it trains once per seed
(:func:`nicu_arm.sweep.trial.run_job`, one job per seed, in parallel on the engine) and its
value is the mean over the seeds of the chosen objective, in mm (lower is better).

The study lives in ``directory/study.journal`` (Optuna's journal storage): a sweep killed at
any moment and started again with the same arguments continues where it stopped and never
re-runs a completed trial. A grid point is stored only once all its seeds are done; a range
search's trials that were running when the sweep was killed are marked failed and replaced.
A run that raises fails its trial and the sweep goes on; a worker that dies stops the sweep
(:class:`SweepError`), to be continued by running it again.
The setup (:class:`~nicu_arm.sweep.study_setup.Setup`: robot, arm, method, budget, seeds,
objective, test cadence; and the kind of space) is stored with the study; another setup in the
same directory is refused.

After every trial ``results.csv`` and ``best.yaml`` are rewritten, at the end ``heatmap.png``
(:mod:`nicu_arm.sweep.outputs`). Progress goes to the optional callback, never to the terminal.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, BrokenExecutor, Future, wait
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import optuna
from optuna.storages import JournalStorage
from optuna.storages.journal import JournalFileBackend
from optuna.trial import TrialState

from nicu_arm.atomic import FILE_MODE, make_directories
from nicu_arm.errors import SweepError
from nicu_arm.sweep import outputs
from nicu_arm.sweep.choices import OBJECTIVES, SAMPLERS
from nicu_arm.sweep.engines import Engine
from nicu_arm.sweep.space import Grid, Ranges, Space
from nicu_arm.sweep.study_setup import Setup
from nicu_arm.sweep.trial import JobResult, run_job

__all__ = [
    "STUDY_FILE",
    "Setup",
    "SweepSummary",
    "TrialRecord",
    "check_directory",
    "open_study",
    "run_sweep",
]

STUDY_FILE = "study.journal"
STUDY_NAME = "sweep"


@dataclass(frozen=True)
class TrialRecord:
    """A finished trial: its number, parameters, value (mm; NaN if it failed), per-seed results
    (:meth:`JobResult.to_dict`) and the error of a failed one."""

    number: int
    params: dict[str, Any]
    value: float
    results: list[dict[str, Any]]
    error: str | None = None


@dataclass
class SweepSummary:
    """What a call of :func:`run_sweep` did: trials run now, found complete, failed; the best."""

    ran: int = 0
    already_done: int = 0
    failed: list[TrialRecord] = field(default_factory=list)
    best: TrialRecord | None = None


ProgressFn = Callable[[int, int, TrialRecord], None]


def _storage(directory: Path) -> JournalStorage:
    make_directories(directory)
    journal = directory / STUDY_FILE
    # Optuna would create it 0666 less the umask; made here it is never world-writable
    os.close(os.open(journal, os.O_WRONLY | os.O_CREAT | os.O_APPEND, FILE_MODE))
    return JournalStorage(JournalFileBackend(str(journal)))


def open_study(directory: Path, sampler: optuna.samplers.BaseSampler | None = None) -> optuna.Study:
    """The study in ``directory`` (created when missing)."""
    return optuna.create_study(
        study_name=STUDY_NAME,
        storage=_storage(directory),
        direction="minimize",
        sampler=sampler,
        load_if_exists=True,
    )


def _check_setup(study: optuna.Study, setup: Setup, kind: str) -> None:
    wanted = {**asdict(setup), "seeds": list(setup.seeds), "space": kind}
    stored = study.user_attrs.get("setup")
    if stored is None:
        study.set_user_attr("setup", wanted)
        return
    differ = sorted(k for k in wanted if stored.get(k) != wanted[k])
    if differ:
        was = ", ".join(f"{k} {stored.get(k)!r}" for k in differ)
        raise SweepError(
            f"the study here was run with {was}; pick another --out for a different setup"
        )


def check_directory(directory: str | Path, setup: Setup, space: Space) -> None:
    """Refuse early (:class:`SweepError`) when ``directory`` holds a study of another setup."""
    if (Path(directory) / STUDY_FILE).is_file():
        study = open_study(Path(directory))
        _check_setup(study, setup, "grid" if isinstance(space, Grid) else "ranges")


def _key(params: dict[str, Any]) -> tuple[tuple[str, Any], ...]:
    return tuple(sorted(params.items()))


def record_of(trial: optuna.trial.FrozenTrial) -> TrialRecord:
    """A stored trial as a :class:`TrialRecord`."""
    value = float(trial.value) if trial.value is not None else float("nan")
    return TrialRecord(
        trial.number,
        dict(trial.params),
        value,
        list(trial.user_attrs.get("results", [])),
        trial.user_attrs.get("error"),
    )


@dataclass
class _Open:
    """A trial in flight: its parameters, the optuna trial (range search only), results."""

    params: dict[str, Any]
    trial: optuna.Trial | None
    remaining: int
    results: dict[int, JobResult] = field(default_factory=dict)
    error: str | None = None


class _Loop:
    """Keeps the engine busy with jobs and writes each finished trial to the study."""

    def __init__(self, study: optuna.Study, setup: Setup, space: Space, trials: int | None) -> None:
        self.study, self.setup, self.space = study, setup, space
        self.summary = SweepSummary()
        complete = [t for t in study.trials if t.state == TrialState.COMPLETE]
        self.summary.already_done = len(complete)
        self.pending: list[dict[str, Any]] = []
        self.to_ask = 0
        if isinstance(space, Grid):
            done = {_key(t.params) for t in complete}
            points = space.points()
            self.pending = [p for p in points if _key(p) not in done]
            self.summary.already_done = len(points) - len(self.pending)
            self.total = len(points)
        else:
            for stale in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
                study.tell(stale.number, state=TrialState.FAIL)  # killed with its sweep
            self.total = trials or 0
            self.to_ask = max(0, self.total - len(complete))

    def next_trial(self) -> _Open | None:
        if isinstance(self.space, Grid):
            if not self.pending:
                return None
            return _Open(self.pending.pop(0), None, len(self.setup.seeds))
        assert isinstance(self.space, Ranges)
        if self.to_ask == 0:
            return None
        self.to_ask -= 1
        trial = self.study.ask(self.space.distributions)
        return _Open(dict(trial.params), trial, len(self.setup.seeds))

    def finish(self, done: _Open) -> TrialRecord:
        results = [done.results[s].to_dict() for s in self.setup.seeds if s in done.results]
        measure = OBJECTIVES[self.setup.objective]
        value = None if done.error else float(np.mean([r[measure] for r in results]))
        state = TrialState.FAIL if done.error else TrialState.COMPLETE
        attrs: dict[str, Any] = {"results": results}
        if done.error:
            attrs["error"] = done.error
        if done.trial is None:
            distributions: dict[str, optuna.distributions.BaseDistribution] = {
                name: optuna.distributions.CategoricalDistribution([value_])
                for name, value_ in done.params.items()
            }
            frozen = optuna.trial.create_trial(
                state=state,
                value=value,
                params=done.params,
                distributions=distributions,
                user_attrs=attrs,
            )
            self.study.add_trial(frozen)
            number = len(self.study.trials) - 1
        else:
            for key, item in attrs.items():
                done.trial.set_user_attr(key, item)
            self.study.tell(done.trial, value, state=state)
            number = done.trial.number
        return TrialRecord(
            number, done.params, float("nan") if value is None else value, results, done.error
        )


def run_sweep(
    directory: str | Path,
    setup: Setup,
    space: Space,
    engine: Engine,
    *,
    trials: int | None = None,
    sampler: str = "tpe",
    sampler_seed: int = 0,
    progress: ProgressFn | None = None,
) -> SweepSummary:
    """Run the study in ``directory`` until every trial is complete; see the module docstring.

    ``trials`` (range spaces only) is the number of complete trials wanted in all, counting
    those of earlier runs; ``sampler`` is ``tpe`` or ``random``. ``progress(done, total, record)``
    is called after every finished trial.
    """
    directory = Path(directory)
    if isinstance(space, Ranges) and (trials is None or trials < 1):
        raise SweepError("a range search needs --trials N (at least 1)")
    if sampler not in SAMPLERS:
        raise SweepError(f"unknown sampler {sampler!r}; choose one of {SAMPLERS}")
    chooser = (
        optuna.samplers.TPESampler(seed=sampler_seed)
        if sampler == "tpe"
        else optuna.samplers.RandomSampler(seed=sampler_seed)
    )
    study = open_study(directory, chooser)
    _check_setup(study, setup, "grid" if isinstance(space, Grid) else "ranges")
    loop = _Loop(study, setup, space, trials)
    finished = loop.summary.already_done
    running: dict[Future[JobResult], tuple[_Open, int]] = {}

    def fill() -> None:
        while not running or len(running) + len(setup.seeds) <= engine.slots:
            item = loop.next_trial()
            if item is None:
                return
            for seed in setup.seeds:
                future = engine.executor.submit(run_job, setup.job(item.params, seed))
                running[future] = (item, seed)

    fill()
    while running:
        done, _ = wait(running, return_when=FIRST_COMPLETED)
        for future in done:
            item, seed = running.pop(future)
            try:
                item.results[seed] = future.result()
            except BrokenExecutor as error:  # the engine, not the trial: stop, resume later
                raise SweepError(
                    f"a worker died ({error}); completed trials are kept: run the same command "
                    "to continue"
                ) from None
            except Exception as error:  # a failed run fails its trial, not the sweep
                item.error = f"seed {seed}: {type(error).__name__}: {error}"
            item.remaining -= 1
            if item.remaining:
                continue
            record = loop.finish(item)
            finished += 1
            loop.summary.ran += 1
            if record.error:
                loop.summary.failed.append(record)
            outputs.write_tables(study, setup, directory)
            if progress is not None:
                progress(finished, loop.total, record)
        fill()
    outputs.write_tables(study, setup, directory)
    title = f"{setup.robot}, {setup.method}, {setup.samples:,} samples a run"
    outputs.plot_heatmap(study, directory / outputs.HEATMAP_FILE, setup.objective, title)
    complete = [t for t in study.trials if t.state == TrialState.COMPLETE]
    if complete:
        loop.summary.best = record_of(min(complete, key=lambda t: float(t.value or 0.0)))
    elif loop.summary.failed:
        raise SweepError(f"every trial failed; the first: {loop.summary.failed[0].error}")
    return loop.summary
