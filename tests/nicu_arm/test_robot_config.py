"""Robot configs load, validate and name the bad field when they are wrong."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
import yaml

from hal.errors import ConfigError
from nicu_arm.robot_config import known_benches, known_robots, load_robot, robot_config_path


def test_nicu_right_arm() -> None:
    robot = load_robot("nicu")
    assert robot.name == "nicu"
    assert [j.servo_id for j in robot.joints] == [11, 12, 13, 14, 15, 16]
    assert [j.model for j in robot.joints] == ["MX-64"] * 4 + ["MX-28"] * 2
    assert [j.name for j in robot.learn_joints] == [
        "arm_yaw",
        "shoulder_pitch",
        "shoulder_roll",
        "elbow",
    ]
    spans = [math.degrees(j.limits[1] - j.limits[0]) for j in robot.learn_joints]
    assert spans == pytest.approx([60, 20, 90, 90])
    assert robot.urdf_path.is_file()
    assert any(j.sim_mounting_offset != 2048 for j in robot.joints)


def test_shipped_robots_load() -> None:
    assert {"nicu", "suralp", "planar5"} <= set(known_robots())
    for name in known_robots():
        assert load_robot(name).joints


def test_unknown_robot_lists_the_known_ones() -> None:
    with pytest.raises(ConfigError, match=r"known robots: .*nicu.* \(benches: pendulum-mx64\)"):
        robot_config_path("nicu_typo")


def test_a_bench_opens_like_a_robot_and_is_not_listed_among_them() -> None:
    assert known_benches() == ["pendulum-mx64"]
    assert not set(known_benches()) & set(known_robots())
    assert load_robot("pendulum-mx64").joints[0].model == "MX-64"


def broken_copy(tmp_path: Path, edit) -> Path:
    document = yaml.safe_load(robot_config_path("nicu").read_text(encoding="utf-8"))
    edit(document)
    document["urdf"] = str(load_robot("nicu").urdf_path)
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(document), encoding="utf-8")
    return path


@pytest.mark.parametrize(
    ("edit", "field", "expected"),
    [
        (lambda d: d["joints"][1].pop("servo_id"), "joints[1].servo_id", "missing"),
        (lambda d: d["joints"][0].update(model="AX-12"), "joints[0].model", "unknown model"),
        (lambda d: d["joints"][2].update(direction=2), "joints[2].direction", "1 or -1"),
        (lambda d: d["joints"][3].update(servo_id=11), "joints[3].servo_id", "duplicate"),
        (lambda d: d["joints"][0].update(limits_deg=[10, -10]), "joints[0].limits_deg", "below"),
        (lambda d: d["bus"].update(baudrate="fast"), "bus.baudrate", "expected int"),
        (lambda d: d["home_deg"].update(arm_yaw=170), "home_deg.arm_yaw", "outside"),
        (lambda d: d["safety"].pop("torque_limit"), "safety.torque_limit", "missing"),
    ],
)
def test_bad_config_names_file_and_field(tmp_path: Path, edit, field: str, expected: str) -> None:
    path = broken_copy(tmp_path, edit)
    with pytest.raises(ConfigError) as caught:
        load_robot(path)
    assert caught.value.field == field
    assert expected in caught.value.problem
    assert str(path) in str(caught.value)


def test_a_robot_config_must_speak_its_servos_protocol(tmp_path: Path) -> None:
    document = yaml.safe_load(robot_config_path("nicu").read_text(encoding="utf-8"))
    document["urdf"] = str(load_robot("nicu").urdf_path)
    document["joints"][0]["model"] = "XM430-W350"
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(document), encoding="utf-8")
    mismatch = r"speaks Protocol 2\.0, the robot's bus\.protocol is 1\.0"
    with pytest.raises(ConfigError, match=mismatch):
        load_robot(path)


@pytest.mark.parametrize(
    ("robot", "edit", "field", "expected"),
    [
        ("omx", lambda d: d["eeprom"].update(max_torque=1023), "eeprom.max_torque", "no writable"),
        ("nicu", lambda d: d["eeprom"].update(pwm_limit=885), "eeprom.pwm_limit", "no writable"),
        ("omx", lambda d: d["safety"].update(torque_limit=1023), "safety.torque_limit", "goal_pwm"),
        ("nicu", lambda d: d["safety"].update(moving_speed=1500), "safety.moving_speed", "0..1023"),
        ("nicu", lambda d: d["bus"].update(fast_sync_read=True), "bus.fast_sync_read", "2.0"),
    ],
)
def test_settings_use_the_registers_of_the_robots_protocol(
    tmp_path: Path, robot: str, edit, field: str, expected: str
) -> None:
    document = yaml.safe_load(robot_config_path(robot).read_text(encoding="utf-8"))
    document["urdf"] = str(load_robot(robot).urdf_path)
    edit(document)
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(document), encoding="utf-8")
    with pytest.raises(ConfigError) as caught:
        load_robot(path)
    assert caught.value.field == field
    assert expected in caught.value.problem
