"""The same sweep on a Dask cluster: a LocalCluster on localhost, started inside the test."""

from __future__ import annotations

import csv
from collections.abc import Iterator
from pathlib import Path

import pytest
import yaml

from nicu_arm.cli import main
from nicu_arm.errors import EngineError
from nicu_arm.sweep.engines import dask_scheduler

distributed = pytest.importorskip("distributed")

GRID = "hidden=0,5;perturbation=0.1,0.233"


@pytest.fixture
def scheduler() -> Iterator[str]:
    """A scheduler with two worker threads in this process (in-process transport only)."""
    cluster = distributed.LocalCluster(
        n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None
    )
    with cluster:
        yield cluster.scheduler_address


def test_grid_on_a_dask_scheduler(
    scheduler: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "sweep"
    args = [
        "sweep",
        "--method",
        "thesis",
        "--samples",
        "300",
        "--test-every",
        "100",
        "--out",
        str(out),
        "--grid",
        GRID,
        "--dask-scheduler",
        scheduler,
    ]
    assert main(args) == 0
    printed = capsys.readouterr().out
    assert f"Dask scheduler {scheduler} (2 threads)" in printed
    assert "4 trial(s) run now, 0 already complete" in printed
    rows = list(csv.DictReader((out / "results.csv").open()))
    assert len(rows) == 4 and all(float(r["mean_over_tests_mm"]) > 0 for r in rows)
    assert (out / "heatmap.png").is_file() and (out / "best.yaml").is_file()


def test_unreachable_scheduler_is_an_engine_error() -> None:
    with (
        pytest.raises(EngineError, match="cannot reach the Dask scheduler"),
        dask_scheduler("tcp://127.0.0.1:9", timeout_s=1.0),
    ):
        pass


def _tiny(out: Path, scheduler: str, *options: str) -> list[str]:
    return [
        "sweep",
        "--samples",
        "200",
        "--test-every",
        "100",
        "--out",
        str(out),
        "--grid",
        "hidden=0",
        "--dask-scheduler",
        scheduler,
        *options,
    ]


def test_seed_and_backend_are_the_other_commands_words(
    scheduler: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert (
        main(_tiny(tmp_path / "new", scheduler, "--seed", "3", "4", "--backend", "kinematic")) == 0
    )
    assert "deprecated" not in capsys.readouterr().err
    best = yaml.safe_load((tmp_path / "new" / "best.yaml").read_text())
    assert best["seeds"] == [3, 4] and best["arm"] == "kinematic"


def test_the_old_spellings_still_continue_a_study_with_a_deprecation_line(
    scheduler: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "old"
    assert main(_tiny(out, scheduler, "--seed", "3", "--backend", "kinematic")) == 0
    capsys.readouterr()
    assert main(_tiny(out, scheduler, "--seeds", "3", "--arm", "kinematic")) == 0
    printed = capsys.readouterr()
    assert "0 trial(s) run now, 1 already complete" in printed.out
    assert "warning: --seeds is deprecated and will be removed; use --seed" in printed.err
    assert (
        "warning: --arm is deprecated and will be removed; use --backend kinematic" in printed.err
    )


def test_old_and_new_spelling_together_is_a_usage_error(
    scheduler: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(_tiny(tmp_path / "both", scheduler, "--seed", "1", "--seeds", "2")) == 2
    assert "give only --seed" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["sweep", "--help"])
    usage = capsys.readouterr().out
    assert "--seed SEED" in usage and "--backend {kinematic,sim}" in usage
    assert "--seeds" not in usage and "--arm" not in usage
