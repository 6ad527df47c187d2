"""`--backend serial` against `nicu-arm virtual-bus` behaves like the simulator."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from reaching import reachable_goal

from nicu_arm.cli import main

pytestmark = pytest.mark.slow  # subprocesses


@pytest.fixture
def virtual_bus(data_home: Path) -> Iterator[str]:
    """A `nicu-arm virtual-bus` process for the NICU; yields its device path."""
    process = subprocess.Popen(
        [sys.executable, "-m", "nicu_arm", "virtual-bus", "--robot", "nicu"],
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        text=True,
        env={**os.environ, "NICU_ARM_HOME": str(data_home)},
    )
    assert process.stdout is not None
    try:
        yield process.stdout.readline().strip()
    finally:
        process.send_signal(signal.SIGTERM)
        process.wait(timeout=20)


def reach(capsys: pytest.CaptureFixture[str], *args: str) -> dict:
    code = main(["reach", *args, "--json"])
    out = capsys.readouterr().out
    assert code == 0, out
    return json.loads(out.splitlines()[-1])


def test_serial_reach_matches_the_simulator_within_a_millimetre(
    virtual_bus: str, nicu_weights: Path, data_home: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    goal = [str(v) for v in reachable_goal(11)]
    on_sim = reach(capsys, *goal, "--weights", str(nicu_weights))
    sim_calibration = data_home / "calibration" / "nicu-sim.yaml"
    on_serial = reach(
        capsys,
        *goal,
        "--weights",
        str(nicu_weights),
        "--backend",
        "serial",
        "--port",
        virtual_bus,
        "--calibration",
        str(sim_calibration),
    )
    assert on_serial["error_mm"] <= 1.0
    assert np.linalg.norm(np.subtract(on_serial["reached"], on_sim["reached"])) * 1000 <= 1.0


def test_serial_babble_learns_through_the_pty(
    virtual_bus: str, data_home: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["calibrate", "--backend", "sim", "--no-eeprom"]) == 0
    out = tmp_path / "serial-run"
    code = main(
        [
            "babble",
            "--backend",
            "serial",
            "--port",
            virtual_bus,
            "--samples",
            "40",
            "--method",
            "thesis",
            "--out",
            str(out),
            "--calibration",
            str(data_home / "calibration" / "nicu-sim.yaml"),
        ]
    )
    assert code == 0, capsys.readouterr().err
    summary = json.loads((out / "run.json").read_text())
    assert summary["backend"] == "serial" and summary["samples"] == 40
