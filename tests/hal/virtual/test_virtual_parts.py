"""The parts of a virtual servo on their own: the memory image's verdicts, the firmware driven
without any protocol's dispatch (the seam a second protocol's dispatch uses)."""

from __future__ import annotations

import math

import pytest

from hal.control_table import control_table
from hal.virtual import KinematicJoint
from hal.virtual.firmware import Firmware
from hal.virtual.joint_model import DriveCommand
from hal.virtual.memory import MemoryImage, WriteCheck

MX28 = control_table("MX-28")
GOAL = MX28["goal_position"].address
LOCK = MX28["lock"].address


def powered_image() -> MemoryImage:
    image = MemoryImage(MX28)
    image.load_eeprom_defaults()
    image.load_ram_defaults()
    return image


def test_reads_the_memory_takes_and_refuses() -> None:
    image = powered_image()
    assert image.readable(0, image.size)
    assert image.readable(37, 2)  # starts inside Present Position
    assert image.readable(44, 3)  # spans the reserved byte 45
    assert not image.readable(0, 0)
    assert not image.readable(52, 1)  # a gap of the MX-28
    assert not image.readable(image.size - 1, 2)  # past the end
    assert not image.readable(image.size, 1)
    assert image.data[3] == 1  # ID 1 after the factory defaults


@pytest.mark.parametrize(
    ("address", "data", "verdict"),
    [
        (GOAL, (2000).to_bytes(2, "little"), WriteCheck.OK),
        (GOAL, b"", WriteCheck.NO_REGISTER),  # no data
        (GOAL + 1, b"\x01", WriteCheck.NO_REGISTER),  # half a register
        (GOAL, b"\x01", WriteCheck.NO_REGISTER),  # the other half missing
        (52, b"\x01", WriteCheck.NO_REGISTER),  # no register
        (MX28["present_position"].address, b"\x00\x00", WriteCheck.READ_ONLY),  # read-only
        (GOAL, (4096).to_bytes(2, "little"), WriteCheck.OUT_OF_RANGE),  # outside 0..4095
    ],
)
def test_write_verdicts(address: int, data: bytes, verdict: WriteCheck) -> None:
    image = powered_image()
    before = bytes(image.data)
    assert image.check_write(address, data) is verdict
    assert bytes(image.data) == before  # a check changes nothing


def test_angle_limits_hold_in_joint_mode_only() -> None:
    image = powered_image()
    image.set("cw_angle_limit", 1000)
    image.set("ccw_angle_limit", 3000)
    goal_500 = (500).to_bytes(2, "little")
    assert image.check_write(GOAL, goal_500) is WriteCheck.ANGLE_LIMIT
    image.set("cw_angle_limit", 0)
    image.set("ccw_angle_limit", 0)  # wheel mode
    assert image.check_write(GOAL, goal_500) is WriteCheck.OK
    image.set("cw_angle_limit", 4095)
    image.set("ccw_angle_limit", 4095)  # multi-turn mode
    assert image.check_write(GOAL, goal_500) is WriteCheck.OK


def test_lock_freezes_eeprom_and_itself() -> None:
    image = powered_image()
    image.write(LOCK, b"\x01")
    assert image.check_write(MX28["id"].address, b"\x05") is WriteCheck.LOCKED
    assert image.check_write(LOCK, b"\x00") is WriteCheck.LOCKED
    assert image.check_write(GOAL, (100).to_bytes(2, "little")) is WriteCheck.OK  # RAM


def test_power_on_forgets_a_registered_write() -> None:
    image = powered_image()
    image.registered = (GOAL, b"\x00\x01")
    image.load_ram_defaults()
    assert image.registered is None


class RecordingJoint(KinematicJoint):
    """A kinematic joint that keeps the last drive command it was given."""

    def command(self, drive: DriveCommand) -> None:
        self.last = drive
        super().command(drive)


def test_the_firmware_runs_without_a_dispatch() -> None:
    """What any protocol's dispatch does: check, write, tell the firmware; read after refreshing."""
    image = MemoryImage(MX28)
    image.load_eeprom_defaults()
    joint = RecordingJoint(MX28.physical, math.pi)
    firmware = Firmware(image, joint)
    assert image.get("goal_position") == image.get("present_position") == 2048
    for name, value in (("torque_enable", 1), ("goal_position", 3072)):
        address, data = MX28[name].address, value.to_bytes(MX28[name].size, "little")
        assert image.check_write(address, data) is WriteCheck.OK
        firmware.after_write(image.write(address, data))
    assert joint.last.torque_enabled
    assert joint.last.goal_angle == pytest.approx(1.5 * math.pi)
    assert joint.last.max_torque == pytest.approx(MX28.physical.stall_torque_nm)
    for _ in range(200):
        joint.advance(0.01)
        firmware.advance(0.01)
    firmware.now = 1.5
    firmware.refresh_present()
    assert image.get("present_position") == 3072
    assert image.get("realtime_tick") == 1500
    firmware.set_overload(True)  # the default Shutdown mask cuts the torque
    assert image.get("torque_limit") == 0 and joint.last.max_torque == 0
