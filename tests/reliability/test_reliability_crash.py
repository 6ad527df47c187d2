"""Crashes: `nicu-arm babble` SIGKILLed at random moments and resumed each time finishes, its
weights load, and a kill repeats at most one checkpoint interval of samples."""

from __future__ import annotations

import json
import os
import random
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from nicu_arm.learning.model import load_model
from nicu_arm.learning.storage import read_npz

pytestmark = pytest.mark.slow  # subprocesses

TARGET = 1200  # each kill lands after at most 3 checkpoints and 0.1 s: well before the end
EVERY = 30
KILLS = 3


def checkpoint_samples(out: Path) -> int | None:
    path = out / "checkpoint.npz"
    if not path.is_file():
        return None
    return int(read_npz(path)[1]["samples"])


def last_count(stderr: str) -> int:
    """The last sample count of the run that the progress bar printed (a lower bound of the
    samples made; the bar counts the run's total, resumes included)."""
    counts = re.findall(r"(\d+)/\d+ \[", stderr)
    return int(counts[-1]) if counts else 0


def test_sigkill_at_random_moments_then_resume_finishes_the_run(tmp_path: Path) -> None:
    out = tmp_path / "run"
    env = {**os.environ, "NICU_ARM_HOME": str(tmp_path / "home")}
    rng = random.Random(3)
    kills = 0
    history = []
    for _ in range(KILLS + 3):
        start = checkpoint_samples(out)
        command = [
            sys.executable,
            "-m",
            "nicu_arm",
            "babble",
            "--method",
            "thesis",
            "--out",
            str(out),
            "--checkpoint-every",
            str(EVERY),
            "--progress",
            "bar",
        ]
        if start is None:
            command += ["--samples", str(TARGET)]
        else:
            command += ["--resume"]  # finishes the run at its TARGET total
        process = subprocess.Popen(
            command, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
        )
        if kills < KILLS:
            # A kill lands at a random moment after one to three new checkpoints, by samples
            # rather than by time, so that a fast machine does not finish the run first.
            threshold = (start or 0) + EVERY * rng.randint(1, 3)
            deadline = time.monotonic() + 60
            while process.poll() is None and time.monotonic() < deadline:
                now = checkpoint_samples(out)
                if now is not None and now >= threshold:
                    break
                time.sleep(0.01)
            time.sleep(rng.uniform(0.0, 0.1))
            process.send_signal(signal.SIGKILL)
            _, stderr = process.communicate(timeout=30)
            if process.returncode == -signal.SIGKILL:
                kills += 1
                after = checkpoint_samples(out)
                assert after is not None
                reached = max(start or 0, last_count(stderr))
                history.append((start, reached, after))
                assert reached - after <= EVERY, history  # at most one interval repeated
                assert after >= (start or 0)
                continue
        else:
            _, stderr = process.communicate(timeout=120)
        assert process.returncode == 0, stderr
        break
    assert kills == KILLS, history
    summary = json.loads((out / "run.json").read_text())
    assert summary["samples"] == TARGET
    assert checkpoint_samples(out) == TARGET
    assert not [p.name for p in out.iterdir() if p.name.startswith(".")]  # no torn leftovers
    model = load_model(out / "weights.npz")
    assert model.meta["samples"] == TARGET
