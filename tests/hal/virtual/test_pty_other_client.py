"""Another Dynamixel client than the SDK over the pty: pypot's DxlIO (its own packet code on
pyserial), when installed (``pip install --no-deps pypot``: DxlIO needs only pyserial and
numpy); skipped otherwise."""

from __future__ import annotations

import time

import pytest

from hal.virtual import PtyServer
from nicu_arm.robot_config import load_robot
from nicu_arm.simulator.hardware import build_kinematic_bus

dxl_io = pytest.importorskip("pypot.dynamixel.io")


@pytest.mark.parametrize("realtime", [False, True], ids=["lockstep", "realtime"])
def test_pypot_finds_the_servos_and_reads_after_a_pause(realtime: bool) -> None:
    bus = build_kinematic_bus(load_robot("nicu"))
    with (
        PtyServer(bus, realtime=realtime) as server,
        dxl_io.DxlIO(server.path, baudrate=1_000_000, timeout=0.05, use_sync_read=False) as dxl,
    ):
        assert dxl.scan(range(10, 18)) == [11, 12, 13, 14, 15, 16]
        time.sleep(0.2)
        assert dxl.ping(11)
        positions = dxl.get_present_position([11, 12, 13])
        assert len(positions) == 3
        assert all(-180.0 <= angle <= 180.0 for angle in positions)
