"""The plotter: a forked process draws a run's plots, the same files as drawing them here."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from nicu_arm.learning.figure_process import (
    NICENESS,
    PlotJob,
    Plotter,
    draw_here,
    plotter_available,
)

pytestmark = pytest.mark.skipif(not plotter_available(), reason="needs fork")

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _jobs(directory: Path) -> list[PlotJob]:
    rng = np.random.default_rng(1)
    positions = rng.normal(0.0, 0.1, (500, 3))
    goals, errors = positions[:20], rng.uniform(0.0, 80.0, 20)
    return [
        ("plot_workspace", (positions, directory / "workspace.png"), {"title": "test"}),
        ("plot_fixed_errors", (goals, errors, directory / "fixed_errors.png"), {"title": "test"}),
    ]


def test_the_plotter_draws_what_drawing_here_draws(tmp_path: Path) -> None:
    here, there = tmp_path / "here", tmp_path / "there"
    here.mkdir()
    there.mkdir()
    draw_here(_jobs(here))
    with Plotter() as plotter:
        plotter.start(_jobs(there))
        plotter.finish()
        process = plotter._process
    assert not process.is_alive()
    for name in ("workspace.png", "fixed_errors.png"):
        assert (there / name).read_bytes().startswith(PNG_SIGNATURE)
        assert (there / name).read_bytes() == (here / name).read_bytes()


@pytest.mark.parametrize("failing", [0, 1])
def test_a_plot_that_fails_there_raises_here(tmp_path: Path, failing: int) -> None:
    """Whether the plotter draws it itself (the first job) or a copy of it does."""
    jobs = _jobs(tmp_path / "first")
    jobs[failing] = ("plot_workspace", ("not positions", tmp_path / "w.png"), {"title": "test"})
    (tmp_path / "first").mkdir()
    with Plotter() as plotter:
        plotter.start(jobs)
        with pytest.raises(RuntimeError, match=r"(?s)drawing the plots failed:.*ValueError"):
            plotter.finish()
        plotter.start(_jobs(tmp_path))  # it goes on serving
        plotter.finish()
    assert (tmp_path / "workspace.png").is_file()


def test_the_plotter_yields_its_core(tmp_path: Path) -> None:
    """It runs at a lower priority than the main process, whose own stays as it was."""
    ours = os.getpriority(os.PRIO_PROCESS, 0)
    with Plotter() as plotter:
        plotter.start(_jobs(tmp_path))
        plotter.finish()  # the plotter has set its priority before it draws
        theirs = os.getpriority(os.PRIO_PROCESS, plotter._process.pid or 0)
    assert theirs == min(ours + NICENESS, 19)
    assert os.getpriority(os.PRIO_PROCESS, 0) == ours
