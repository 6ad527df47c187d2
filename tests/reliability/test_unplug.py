"""An adapter that vanishes mid-run (the pty closed under it): the run ends with a checkpoint and
a one-line message, and --resume finishes it once a port is back."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from hal.virtual import PtyServer
from nicu_arm.calibration import nominal_sim_calibration
from nicu_arm.robot_config import load_robot
from nicu_arm.simulator.hardware import build_kinematic_bus

pytestmark = pytest.mark.slow  # subprocesses


def _babble(port: str, out: Path, calibration: Path, *extra: str) -> subprocess.Popen[str]:
    command = [
        sys.executable,
        "-m",
        "nicu_arm",
        "babble",
        "--backend",
        "serial",
        "--port",
        port,
        "--calibration",
        str(calibration),
        "--out",
        str(out),
        "--progress",
        "none",
        "--method",
        "thesis",
        *extra,
    ]
    env = {**os.environ, "NICU_ARM_HOME": str(out.parent / "home")}
    return subprocess.Popen(
        command, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )


def test_unplugged_mid_run_saves_and_resumes(tmp_path: Path) -> None:
    robot = load_robot("nicu")
    calibration = tmp_path / "cal.yaml"
    nominal_sim_calibration(robot).save(calibration)
    out = tmp_path / "run"
    server = PtyServer(build_kinematic_bus(robot))
    server.start()
    process = _babble(server.path, out, calibration, "--samples", "120", "--checkpoint-every", "10")
    deadline = time.monotonic() + 60
    while not (out / "checkpoint.npz").exists() and time.monotonic() < deadline:
        time.sleep(0.1)  # babbling over the pty at the real arm's pace: 10 samples take ~1 s
    server.stop()  # the adapter is pulled
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == 1, stderr
    errors = [line for line in stderr.splitlines() if ": error: " in line]
    assert len(errors) == 1 and "stopped working" in errors[0], stderr
    assert "Traceback" not in stderr
    saved = json.loads((out / "run.json").read_text())["samples"]
    assert 10 <= saved < 120
    with PtyServer(build_kinematic_bus(robot)) as again:  # plugged in again, maybe a new path
        resumed = _babble(again.path, out, calibration, "--resume")
        _, stderr = resumed.communicate(timeout=300)
    assert resumed.returncode == 0, stderr
    assert json.loads((out / "run.json").read_text())["samples"] == 120
