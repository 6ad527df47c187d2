"""``nicu-arm status`` shows the URDF joint angle beside the servo's shaft angle."""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest

from nicu_arm.calibration import JointCalibration, nominal_sim_calibration
from nicu_arm.cli import main
from nicu_arm.robot_config import load_robot


def _rows(out: str) -> dict[str, list[str]]:
    header, *lines = out.strip().splitlines()
    assert header.split()[3:6] == ["ticks", "servo°", "joint°"]
    return {line.split()[0]: line.split() for line in lines}


def test_joint_degrees_come_from_the_calibration_beside_the_shaft_degrees(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """With a calibration whose zero is 100 ticks below the arm's, every joint reads +100 ticks
    of URDF angle (times its direction) while the shaft still reads ticks x 360/4096."""
    robot = load_robot("nicu")
    nominal = nominal_sim_calibration(robot)
    shifted = {
        name: JointCalibration(
            name, j.servo_id, j.zero_tick - 100, j.direction, j.min_tick, j.max_tick
        )
        for name, j in nominal.joints.items()
    }
    file = tmp_path / "calibration.yaml"
    type(nominal)(robot.name, "sim", shifted).save(file)
    assert main(["status", "--port", "sim:nicu?physics=kinematic", "--calibration", str(file)]) == 0
    rows = _rows(capsys.readouterr().out)
    for joint in robot.joints:
        ticks, servo, urdf = rows[joint.name][3:6]
        assert float(servo) == pytest.approx(int(ticks) * 360 / 4096, abs=0.05)
        expected = math.degrees(shifted[joint.name].to_radians(int(ticks)))
        assert float(urdf) == pytest.approx(expected, abs=0.05)
        assert abs(float(urdf)) == pytest.approx(100 * 360 / 4096, abs=0.05)


def test_without_a_calibration_the_joint_column_is_empty_and_says_how_to_make_one(
    capsys: pytest.CaptureFixture[str],
) -> None:
    assert main(["status", "--port", "sim:nicu?physics=kinematic"]) == 0
    out, err = capsys.readouterr()
    assert all(row[5] == "-" for row in _rows(out).values())
    assert "joint° needs a calibration" in err and "nicu-arm calibrate --robot nicu" in err


def test_after_the_simulator_calibrated_itself_the_zero_pose_reads_zero_degrees(
    capsys: pytest.CaptureFixture[str],
) -> None:
    """The simulated arm starts in its zero pose: 0.0 joint degrees where the shaft reads its
    mounting offset (180.0 for a servo mounted at the centre tick), never -0.0."""
    assert main(["calibrate", "--port", "sim:nicu"]) == 0
    capsys.readouterr()
    assert main(["status", "--port", "sim:nicu?physics=kinematic"]) == 0
    rows = _rows(capsys.readouterr().out)
    assert rows["arm_yaw"][4:6] == ["180.0", "0.0"]
    assert all(row[5] == "0.0" for row in rows.values())


def test_calibrate_prints_no_negative_zero(capsys: pytest.CaptureFixture[str]) -> None:
    """A range that ends at the zero pose reads 0.0, as the ranges of other joints do."""
    assert main(["calibrate", "--port", "sim:nicu"]) == 0
    out = capsys.readouterr().out
    assert not re.search(r"-0\.0+\b", out), out
    shoulder_pitch = next(line for line in out.splitlines() if line.startswith("shoulder_pitch"))
    assert shoulder_pitch.endswith("[-55.0, 0.0]")
