"""A joint's own actuator behind a servo model's registers (robot config ``actuator``)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pybullet as p
import pytest

from hal.control_table import control_table
from hal.errors import ConfigError
from hal.units import load_percent_from_register
from nicu_arm.backends import open_session
from nicu_arm.robot_config import load_robot
from nicu_arm.simulator.motor import DCMotorJoint
from nicu_arm.simulator.spec import SERVOS, Servo
from tests.support.resting import resting_load_percent


def test_actuator_figures_replace_the_models_and_only_for_joints_that_have_one() -> None:
    suralp = load_robot("suralp").joint("shoulder_pitch")
    assert suralp.actuator is not None
    assert suralp.physics.stall_torque_nm == suralp.actuator.stall_torque_nm
    assert suralp.physics.no_load_speed_rpm == suralp.actuator.no_load_speed_rpm
    mx64 = control_table("MX-64").physical
    assert suralp.physics.speed_unit_rpm == mx64.speed_unit_rpm  # the registers stay the MX's
    nicu = load_robot("nicu").joint("elbow")
    assert nicu.actuator is None and nicu.physics == control_table(nicu.model).physical


@pytest.mark.parametrize(
    ("actuator", "message"),
    [
        ("{stall_torque_nm: 0, no_load_speed_rpm: 30}", "stall_torque_nm"),
        ("{stall_torque_nm: 40, no_load_speed_rpm: 200}", "Present Speed range"),
        ("{stall_torque_nm: 40}", "no_load_speed_rpm"),
    ],
)
def test_a_bad_actuator_is_a_config_error_naming_the_field(
    tmp_path: Path, actuator: str, message: str
) -> None:
    text = load_robot("suralp").source.read_text()
    good = "actuator: {stall_torque_nm: 40, no_load_speed_rpm: 30}"
    assert good in text
    path = tmp_path / "arm.yaml"
    path.write_text(text.replace(good, f"actuator: {actuator}", 1))
    with pytest.raises(ConfigError, match=message) as error:
        load_robot(path)
    assert "joints[0].actuator" in str(error.value)


@pytest.mark.parametrize("servo", SERVOS)
def test_suralp_holds_its_arm_out_at_the_load_its_drive_should_report(servo: Servo) -> None:
    """Arm straight out in front (shoulder pitch -90 deg): the shoulder's Present Load is the
    URDF's gravity torque as a fraction of the actuator's stall torque, well inside the limit, on
    the ideal motor; on the DC motor the gearbox friction shares the load, so it reads anywhere in
    the range the motor can rest at (the loop's torque across its resting band), which holds the
    gravity torque."""
    robot = load_robot("suralp")
    joint = robot.joint("shoulder_pitch")
    assert joint.actuator is not None
    with open_session(robot, f"sim:suralp?servo={servo}") as session:
        pose = np.array([robot.home[j.name] for j in robot.joints])
        pose[[0, 1, 2, 3]] = [math.radians(-90), 0.0, 0.0, 0.0]
        session.arm.move(pose)
        session.arm.wait(0.5)
        raw = session.bus.read(joint.servo_id, control_table(joint.model), "present_load")
        shaft = session.simulator.pybullet_world().joints[joint.urdf_joint]
        resting = resting_load_percent(shaft) if isinstance(shaft, DCMotorJoint) else None
    client = p.connect(p.DIRECT)
    try:
        body = p.loadURDF(str(robot.urdf_path), useFixedBase=True, physicsClientId=client)
        p.setGravity(0, 0, -9.81, physicsClientId=client)
        movable = [
            i
            for i in range(p.getNumJoints(body, physicsClientId=client))
            if p.getJointInfo(body, i, physicsClientId=client)[2] == p.JOINT_REVOLUTE
        ]
        q = [0.0] * len(movable)
        q[0] = math.radians(-90)
        gravity = p.calculateInverseDynamics(
            body, q, [0.0] * len(q), [0.0] * len(q), physicsClientId=client
        )[0]
    finally:
        p.disconnect(client)
    expected = 100 * abs(gravity) / joint.actuator.stall_torque_nm
    load = abs(load_percent_from_register(raw))
    if resting is None:
        assert load == pytest.approx(expected, abs=1.0)
    else:
        assert resting[0] * resting[1] > 0  # across the band the loop pushes against the weight
        low, high = sorted(abs(edge) for edge in resting)
        assert low <= expected <= high  # the band holds the gravity torque
        assert low - 1.0 <= load <= high + 1.0  # 1 %: the register's 0.1 % unit and rounding
    limit = robot.safety.max_load_percent * robot.safety.torque_limit / 1023
    assert expected < limit / 2
