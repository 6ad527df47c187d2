"""`nicu-arm virtual-bus` serves the simulated arm on a pty the real SDK opens like a device."""

from __future__ import annotations

import os
import signal
import stat
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from hal.bus import Bus
from hal.control_table import control_table
from nicu_arm.robot_config import load_robot

pytestmark = pytest.mark.slow  # subprocesses


@pytest.fixture(params=["nicu", "omx"])
def served_nicu(
    request: pytest.FixtureRequest,
) -> Iterator[tuple[subprocess.Popen[str], str, str]]:
    """``virtual-bus`` of NICU (Protocol 1.0) and of the OpenManipulator-X (Protocol 2.0)."""
    process = subprocess.Popen(
        [sys.executable, "-m", "nicu_arm", "virtual-bus", "--robot", request.param],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    assert process.stdout is not None
    path = process.stdout.readline().strip()
    try:
        yield process, path, request.param
    finally:
        if process.poll() is None:
            process.kill()
        process.wait(timeout=10)


def test_device_path_first_then_serves_until_sigterm(
    served_nicu: tuple[subprocess.Popen[str], str, str],
) -> None:
    process, path, name = served_nicu
    assert path.startswith("/dev/"), path
    assert stat.S_IMODE(os.stat(path).st_mode) == 0o600
    robot = load_robot(name)
    with Bus.open(path, robot.bus.baudrate, protocol=robot.bus.protocol) as bus:
        for joint in robot.joints:
            assert bus.ping(joint.servo_id) == control_table(joint.model).model_number
        table = control_table(robot.joints[0].model)
        bus.write(11, table, "torque_enable", 1)
        assert bus.read(11, table, "torque_enable") == 1
        # the limp arm came to rest where it lies before the first byte (NICU hangs at URDF
        # zero, the OMX has fallen onto its stops): it stays there
        resting = bus.read(12, table, "present_position")
        time.sleep(0.3)
        assert abs(bus.read(12, table, "present_position") - resting) <= 1
    process.send_signal(signal.SIGTERM)
    assert process.wait(timeout=20) == 0


def test_sigint_stops_cleanly_and_renders(tmp_path: Path) -> None:
    picture = tmp_path / "arm.png"
    process = subprocess.Popen(
        [sys.executable, "-m", "nicu_arm", "virtual-bus", "--render", str(picture)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    assert process.stdout is not None
    assert os.path.exists(process.stdout.readline().strip())
    process.send_signal(signal.SIGINT)
    assert process.wait(timeout=20) == 0
    assert picture.read_bytes()[:4] == b"\x89PNG"


def test_serves_the_dc_motor_at_the_voltage_asked_for() -> None:
    """``--servo dc --voltage 11``: the bench's MX-64 answers and reads 11 V."""
    command = ["virtual-bus", "--robot", "pendulum-mx64", "--servo", "dc", "--voltage", "11"]
    process = subprocess.Popen(
        [sys.executable, "-m", "nicu_arm", *command],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    assert process.stdout is not None
    try:
        path = process.stdout.readline().strip()
        table = control_table("MX-64")
        with Bus.open(path, 1_000_000, protocol=1.0) as bus:
            assert bus.ping(1) == table.model_number
            assert bus.read(1, table, "present_voltage") == 110
        process.send_signal(signal.SIGTERM)
        assert process.wait(timeout=20) == 0
    finally:
        if process.poll() is None:
            process.kill()
            process.wait(timeout=10)
