"""Runs remember their total and checkpoint by wall time; progress off a terminal is lines."""

from __future__ import annotations

import argparse
import io
from pathlib import Path

import numpy as np
import pytest

from nicu_arm.cli.babble import parse_checkpoint_every
from nicu_arm.cli.progress import ProgressReporter
from nicu_arm.learning import BabblingRun, make_method
from nicu_arm.learning.babbling_run import CHECKPOINT_FILE
from nicu_arm.learning.storage import read_npz


class TwoLinkArm:
    """A planar two-link arm (0.2 m links, joints in radians); the hand at z = 0."""

    joint_ranges = np.array([[-1.0, 1.0], [0.0, 1.5]])
    home = np.array([0.0, 0.7])

    def move(self, q: np.ndarray) -> np.ndarray:
        a, b = q
        return np.array(
            [0.2 * np.cos(a) + 0.2 * np.cos(a + b), 0.2 * np.sin(a) + 0.2 * np.sin(a + b), 0.0]
        )


class FakeClock:
    """Wall time (s) that advances by ``step`` at every reading."""

    def __init__(self, step: float) -> None:
        self.now = 0.0
        self.step = step

    def __call__(self) -> float:
        self.now += self.step
        return self.now


def _run(tmp_path: Path, clock: FakeClock, interval: float | None) -> BabblingRun:
    arm = TwoLinkArm()
    method = make_method("motor", arm.joint_ranges, arm.home, seed=0)
    return BabblingRun(
        arm,
        method,
        checkpoint_dir=tmp_path,
        checkpoint_every_samples=10_000,
        checkpoint_interval_s=interval,
        wall_clock=clock,
    )


def test_a_checkpoint_is_written_when_the_interval_has_passed(tmp_path: Path) -> None:
    run = _run(tmp_path, FakeClock(step=1.0), interval=25.0)  # ~one reading per sample
    run.run_to(40)
    _, meta = read_npz(tmp_path / CHECKPOINT_FILE)
    assert 0 < meta["samples"] < 40  # written by time, long before the sample interval
    assert meta["target"] == 40


def test_without_an_interval_only_the_sample_count_checkpoints(tmp_path: Path) -> None:
    run = _run(tmp_path, FakeClock(step=1.0), interval=None)
    run.run_to(40)
    assert not (tmp_path / CHECKPOINT_FILE).exists()


def test_resume_knows_the_total_to_finish(tmp_path: Path) -> None:
    run = _run(tmp_path, FakeClock(step=0.0), interval=None)
    run.run_to(30)
    run.save_checkpoint(tmp_path)
    resumed = BabblingRun.resume(tmp_path, TwoLinkArm())
    assert (resumed.samples, resumed.target) == (30, 30)


@pytest.mark.parametrize(
    ("text", "parsed"), [("500", ("samples", 500)), ("30s", ("seconds", 30.0))]
)
def test_checkpoint_every_takes_samples_or_seconds(text: str, parsed: tuple[str, float]) -> None:
    assert parse_checkpoint_every(text) == parsed


@pytest.mark.parametrize("text", ["0", "-3s", "soon", "0s"])
def test_checkpoint_every_refuses_nonsense(text: str) -> None:
    with pytest.raises(argparse.ArgumentTypeError, match="expected N samples"):
        parse_checkpoint_every(text)


def test_lines_mode_writes_a_line_per_interval_and_one_at_the_end() -> None:
    stream = io.StringIO()
    clock = FakeClock(step=1.0)
    with ProgressReporter(
        "lines",
        100,
        description="babble nicu",
        unit="sample",
        stream=stream,
        clock=clock,
        interval_s=10.0,
    ) as progress:
        for done in range(1, 101):
            progress.update(done, "dense=3.0mm" if done == 50 else None)
    lines = stream.getvalue().splitlines()
    assert 9 <= len(lines) <= 11  # ~100 clock seconds at one line per 10 s, plus the last
    assert lines[-1].startswith("babble nicu: 100/100 samples, ")
    assert lines[-1].endswith("dense=3.0mm")
    assert "\r" not in stream.getvalue()


def test_auto_mode_is_lines_off_a_terminal() -> None:
    reporter = ProgressReporter("auto", 10, description="scan", unit="ping", stream=io.StringIO())
    assert reporter.mode == "lines"
