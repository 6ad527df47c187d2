"""`nicu-arm sweep` on local workers: spaces checked up front, outputs, resume after a kill."""

from __future__ import annotations

import csv
import os
import signal
import socket
import subprocess
import sys
import time
from concurrent.futures import Executor, Future
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path

import optuna
import psutil
import pytest
import yaml
from optuna.trial import TrialState

from nicu_arm.cli import main
from nicu_arm.errors import SpaceError, SweepError
from nicu_arm.learning.model import load_model
from nicu_arm.sweep.engines import Engine, local
from nicu_arm.sweep.space import parse_grid, parse_ranges
from nicu_arm.sweep.study import STUDY_FILE, Setup, open_study, run_sweep

GRID = "hidden=0,5;learning_rate=0.717;perturbation=0.1,0.233"
TINY = ["--robot", "nicu", "--method", "thesis", "--samples", "300", "--test-every", "100"]


def _complete(directory: Path) -> list[optuna.trial.FrozenTrial]:
    return [t for t in open_study(directory).trials if t.state == TrialState.COMPLETE]


def test_unknown_name_is_refused_with_the_valid_names() -> None:
    with pytest.raises(SpaceError, match=r"valid names: .*learning_rate.*perturbation"):
        parse_grid("thesis", "learnig_rate=0.1")
    with pytest.raises(SpaceError, match="max_joint_step"):
        parse_ranges("default", "perturbation=0.1:0.3")


@pytest.mark.parametrize(
    "text", ["hidden=-1", "learning_rate=fast", "learning_rate=0", "activation=relu2", "hidden"]
)
def test_bad_values_are_refused(text: str) -> None:
    with pytest.raises(SpaceError):
        parse_grid("thesis", text)


def test_ranges_become_optuna_distributions() -> None:
    ranges = parse_ranges("thesis", "learning_rate=0.01:1:log;perturbation=0.02:0.35;hidden=0:9")
    lr, e, hidden = (ranges.distributions[n] for n in ("learning_rate", "perturbation", "hidden"))
    assert isinstance(lr, optuna.distributions.FloatDistribution) and lr.log
    assert isinstance(e, optuna.distributions.FloatDistribution) and not e.log
    assert isinstance(hidden, optuna.distributions.IntDistribution) and hidden.high == 9
    with pytest.raises(SpaceError, match="low"):
        parse_ranges("thesis", "perturbation=0.3:0.1")


def test_cli_usage_error_for_a_bad_space(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    code = main(["sweep", *TINY, "--out", str(tmp_path), "--grid", "hiden=1"])
    err = capsys.readouterr().err
    assert code == 2 and "valid names" in err and len(err.strip().splitlines()) == 1


def test_grid_on_local_workers_writes_every_output(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "sweep"
    assert main(["sweep", *TINY, "--out", str(out), "--grid", GRID, "--workers", "2"]) == 0
    assert "4 trial(s) run now, 0 already complete" in capsys.readouterr().out
    assert {"results.csv", "heatmap.png", "best.yaml", STUDY_FILE} <= {
        p.name for p in out.iterdir()
    }
    assert (out / "heatmap.png").read_bytes()[:4] == b"\x89PNG"
    rows = list(csv.DictReader((out / "results.csv").open()))
    assert len(rows) == 4 and {r["state"] for r in rows} == {"complete"}
    assert {(r["hidden"], r["perturbation"]) for r in rows} == {
        ("0", "0.1"),
        ("0", "0.233"),
        ("5", "0.1"),
        ("5", "0.233"),
    }
    for row in rows:
        assert float(row["final_mm"]) > 0 and float(row["dense_mm"]) > 0
        assert int(row["samples"]) == 300 and float(row["samples_per_s"]) > 0
    best = yaml.safe_load((out / "best.yaml").read_text())
    values = [float(r["value_mm"]) for r in rows]
    assert best["value_mm"] == pytest.approx(min(values), abs=1e-3)
    assert best["method"] == "thesis" and best["hyper"]["learning_rate"] == 0.717
    assert best["hyper"]["hidden"] in ([], [5])

    # the same command again runs nothing; babble takes best.yaml (method and hyper-parameters)
    assert main(["sweep", *TINY, "--out", str(out), "--grid", GRID, "--workers", "2"]) == 0
    assert "0 trial(s) run now, 4 already complete" in capsys.readouterr().out
    run = tmp_path / "run"
    args = ["babble", "--hyper", str(out / "best.yaml"), "--samples", "30", "--out", str(run)]
    assert main(args) == 0
    model = load_model(run / "weights.npz")
    assert model.meta["method"] == "thesis"
    assert model.meta["hyper"]["perturbation"] == best["hyper"]["perturbation"]
    assert model.meta["hyper"]["hidden"] == best["hyper"]["hidden"]


def test_another_setup_in_the_same_directory_is_refused(tmp_path: Path) -> None:
    setup = Setup("nicu", "kinematic", "thesis", 100, (0,), test_every=50)
    grid = parse_grid("thesis", "hidden=0")
    with local(1) as engine:
        run_sweep(tmp_path, setup, grid, engine)
        other = Setup("nicu", "kinematic", "thesis", 200, (0,), test_every=50)
        with pytest.raises(SweepError, match="samples 100"):
            run_sweep(tmp_path, other, grid, engine)


class _KilledError(Exception):
    """Stands in for the sweep being killed after a number of finished trials."""


def _stop_after(n: int):  # type: ignore[no-untyped-def]
    def progress(done: int, total: int, record: object) -> None:
        progress.finished += 1  # type: ignore[attr-defined]
        if progress.finished >= n:  # type: ignore[attr-defined]
            raise _KilledError

    progress.finished = 0  # type: ignore[attr-defined]
    return progress


def test_range_search_killed_midway_keeps_its_trials_and_replaces_the_running_one(
    tmp_path: Path,
) -> None:
    setup = Setup("nicu", "kinematic", "thesis", 200, (0,), test_every=100)
    space = parse_ranges("thesis", "learning_rate=0.1:1:log;perturbation=0.05:0.3")
    with local(2) as engine:
        with pytest.raises(_KilledError):
            run_sweep(
                tmp_path, setup, space, engine, trials=3, sampler="random", progress=_stop_after(1)
            )
        first = _complete(tmp_path)
        assert len(first) == 1
        summary = run_sweep(tmp_path, setup, space, engine, trials=3, sampler="random")
    assert summary.already_done == 1 and summary.ran == 2
    complete = _complete(tmp_path)
    assert len(complete) == 3
    assert complete[0].number == first[0].number and complete[0].value == first[0].value
    states = [t.state for t in open_study(tmp_path).trials]
    assert TrialState.RUNNING not in states
    assert (tmp_path / "heatmap.png").read_bytes()[:4] == b"\x89PNG"
    assert yaml.safe_load((tmp_path / "best.yaml").read_text())["value_mm"] == pytest.approx(
        min(t.value for t in complete), abs=1e-3
    )


def test_sweep_killed_with_sigkill_resumes_without_rerunning(tmp_path: Path) -> None:
    out = tmp_path / "sweep"
    command = [
        sys.executable,
        "-m",
        "nicu_arm",
        "sweep",
        *TINY[:-4],
        "--samples",
        "3000",
        "--test-every",
        "1000",
        "--out",
        str(out),
        "--grid",
        GRID,
        "--workers",
        "1",
    ]
    process = subprocess.Popen(
        command,
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
        env=os.environ.copy(),
    )
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and process.poll() is None:
        if (out / STUDY_FILE).is_file() and len(_complete(out)) >= 1:
            break
        time.sleep(0.05)
    os.killpg(process.pid, signal.SIGKILL)
    process.wait()
    before = {t.number: t.value for t in _complete(out)}
    assert 1 <= len(before) < 4, "the sweep should have been killed midway"
    again = subprocess.run(command, capture_output=True, text=True, timeout=120, check=True)
    assert f"{4 - len(before)} trial(s) run now, {len(before)} already complete" in again.stdout
    after = _complete(out)
    assert len(after) == 4 and len({tuple(sorted(t.params.items())) for t in after}) == 4
    assert {t.number: t.value for t in after if t.number in before} == before


class _DeadPool(Executor):
    """An engine whose every worker has died."""

    def submit(self, fn, /, *args, **kwargs):  # type: ignore[no-untyped-def]
        future: Future[object] = Future()
        future.set_exception(BrokenProcessPool("a worker was killed"))
        return future


def test_a_dead_worker_stops_the_sweep_and_fails_no_trial(tmp_path: Path) -> None:
    setup = Setup("nicu", "kinematic", "thesis", 100, (0,), test_every=50)
    with pytest.raises(SweepError, match="run the same command"):
        run_sweep(tmp_path, setup, parse_grid("thesis", "hidden=0,5"), Engine(_DeadPool(), 2, ""))
    assert open_study(tmp_path).trials == []


def _listening(process: psutil.Process) -> set[tuple[str, int]]:
    """The inet addresses ``process`` listens on (TCP) or is bound to (UDP)."""
    return {
        (c.laddr.ip, c.laddr.port)
        for c in process.net_connections(kind="inet")
        if c.status == psutil.CONN_LISTEN or (c.type == socket.SOCK_DGRAM and c.laddr)
    }


def test_local_workers_open_no_network_port() -> None:
    this = psutil.Process()
    before = _listening(this)
    with local(2) as engine:
        pids = {engine.executor.submit(os.getpid).result() for _ in range(4)}
        children = this.children(recursive=True)
        assert pids <= {child.pid for child in children}
        assert all(_listening(child) == set() for child in children)
        assert _listening(this) == before
