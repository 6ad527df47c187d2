"""The robot models are fit for learning: reachable regions, body clearance, joint limits."""

from __future__ import annotations

import itertools
import math
import xml.etree.ElementTree as ET
from collections.abc import Iterator

import numpy as np
import pybullet as p
import pytest

from nicu_arm.kinematics import Kinematics
from nicu_arm.robot_config import RobotConfig, known_benches, known_robots, load_robot

CLEARANCE = 0.005  # m: the arm stays this far from the body over the learning ranges
GRID_STEPS = 7  # samples per learn joint, range ends included


def _grid(robot: RobotConfig) -> np.ndarray:
    """Learn-joint postures (GRID_STEPS ** n, n) covering the learning ranges, in radians."""
    axes = [np.linspace(*j.limits, GRID_STEPS) for j in robot.learn_joints]
    return np.array(list(itertools.product(*axes)))


@pytest.fixture
def nicu_world() -> Iterator[tuple[RobotConfig, int, int]]:
    robot = load_robot("nicu")
    client = p.connect(p.DIRECT)
    body = p.loadURDF(str(robot.urdf_path), useFixedBase=True, physicsClientId=client)
    yield robot, client, body
    p.disconnect(client)


def test_nicu_reaches_in_front_of_the_chest(nicu_world: tuple[RobotConfig, int, int]) -> None:
    """Some reachable hand positions lie in front of the chest, within its width and height."""
    robot, client, body = nicu_world
    (_, y_min, z_min), (chest_front, y_max, z_max) = p.getAABB(body, -1, physicsClientId=client)
    hand = Kinematics.from_robot(robot).forward(_grid(robot))
    in_front = (
        (hand[:, 0] > chest_front + 0.05)
        & (hand[:, 1] > y_min)
        & (hand[:, 1] < y_max)
        & (hand[:, 2] > z_min)
        & (hand[:, 2] < z_max)
    )
    assert in_front.sum() >= 50
    assert np.mean(hand[:, 0] > chest_front) > 0.75


@pytest.mark.parametrize("name", ["nicu", "suralp", "omx"])
def test_arm_clears_the_body_over_the_learning_ranges(name: str) -> None:
    """No link beyond the first learn joint comes within CLEARANCE of the body on a grid.

    The first learn joint's child (NICU's arm-yaw bracket, SURALP's shoulder pitch housing) is
    mounted in the torso; every link after it is checked against every link the arm does not move
    (torso, head, pelvis, legs, the other arm at zero). Wrist and gripper stay at home.
    """
    robot = load_robot(name)
    client = p.connect(p.DIRECT)
    try:
        body = p.loadURDF(str(robot.urdf_path), useFixedBase=True, physicsClientId=client)
        index, parent = {}, {}
        link_name = {-1: p.getBodyInfo(body, physicsClientId=client)[0].decode()}
        for i in range(p.getNumJoints(body, physicsClientId=client)):
            info = p.getJointInfo(body, i, physicsClientId=client)
            index[info[1].decode()] = i
            parent[i] = info[16]
            link_name[i] = info[12].decode()
        first = index[robot.learn_joints[0].urdf_joint]

        def moved_by_first(link: int) -> bool:
            while link >= 0:
                if link == first:
                    return True
                link = parent[link]
            return False

        links = [-1, *parent]
        arm = [link for link in links if moved_by_first(link) and link != first]
        still = [link for link in links if not moved_by_first(link)]
        for joint in robot.joints:
            p.resetJointState(
                body, index[joint.urdf_joint], robot.home[joint.name], physicsClientId=client
            )
        for posture in _grid(robot):
            for joint, value in zip(robot.learn_joints, posture, strict=True):
                p.resetJointState(body, index[joint.urdf_joint], value, physicsClientId=client)
            for a, b in itertools.product(arm, still):
                close = p.getClosestPoints(body, body, CLEARANCE, a, b, physicsClientId=client)
                assert not close, (
                    f"{name}: {link_name[a]} within {CLEARANCE} m of {link_name[b]} at "
                    f"{np.degrees(posture).round(1).tolist()} deg"
                )
    finally:
        p.disconnect(client)


@pytest.mark.parametrize("name", known_robots() + known_benches())
def test_urdf_limits_contain_the_config_limits(name: str) -> None:
    """Each servo joint's config range lies inside the URDF range; effort and velocity are the
    stall torque (N m) and no-load speed (rad/s, to 0.1) of the servo or the joint's actuator."""
    robot = load_robot(name)
    joints = {j.get("name"): j for j in ET.parse(robot.urdf_path).getroot().findall("joint")}
    for joint in robot.joints:
        limit = joints[joint.urdf_joint].find("limit")
        assert limit is not None, joint.urdf_joint
        lower, upper = float(limit.get("lower", "0")), float(limit.get("upper", "0"))
        assert lower <= joint.limits[0] < joint.limits[1] <= upper, joint.urdf_joint
        physics = joint.physics
        velocity = math.radians(physics.no_load_speed_rpm * 6)  # rpm -> rad/s
        assert float(limit.get("effort", "0")) == pytest.approx(physics.stall_torque_nm), (
            joint.urdf_joint
        )
        assert float(limit.get("velocity", "0")) == pytest.approx(velocity, abs=0.05), (
            joint.urdf_joint
        )
