"""The simulated world's URDF: the joints no servo drives are welded, the arm's are not; the
links that cannot move are folded into the base, where they were."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pybullet as p
import pytest

from nicu_arm.kinematics import MOVABLE_JOINT_TYPES, Kinematics
from nicu_arm.robot_config import RobotConfig, load_robot
from nicu_arm.simulator.hardware import open_simulator
from nicu_arm.simulator.spec import SimSpec
from nicu_arm.simulator.world_urdf import write_world_urdf


def test_only_the_servo_joints_stay_movable(tmp_path: Path) -> None:
    robot = load_robot("nicu")
    path = write_world_urdf(robot, None, tmp_path)
    world_joints = Kinematics.from_robot(robot, urdf=path)
    nominal = Kinematics.from_robot(robot)
    q = np.zeros((1, nominal.n_joints))
    assert np.allclose(world_joints.forward(q), nominal.forward(q), atol=1e-12)
    with open_simulator(SimSpec(robot.name)) as hardware:
        movable = set(hardware.pybullet_world().joint_names)
    assert movable == {joint.urdf_joint for joint in robot.joints}
    assert not any(name.startswith("l_") for name in movable)


def _load(client: int, path: Path) -> int:
    body: int = p.loadURDF(
        str(path),
        useFixedBase=True,
        flags=p.URDF_USE_SELF_COLLISION | p.URDF_USE_INERTIA_FROM_FILE,
        physicsClientId=client,
    )
    return body


def _welded_copy(robot: RobotConfig, directory: Path) -> Path:
    """The robot's URDF with the joints no servo drives welded, nothing folded."""
    tree = ET.parse(robot.urdf_path)
    driven = {joint.urdf_joint for joint in robot.joints}
    for joint in tree.getroot().iter("joint"):
        if joint.get("type") in MOVABLE_JOINT_TYPES and joint.get("name") not in driven:
            joint.set("type", "fixed")
    for mesh in tree.getroot().iter("mesh"):
        mesh.set("filename", str((robot.urdf_path.parent / mesh.get("filename", "")).resolve()))
    path = directory / "welded.urdf"
    tree.write(path)
    return path


def _links(client: int, body: int) -> list[str]:
    return [
        p.getJointInfo(body, i, physicsClientId=client)[12].decode()
        for i in range(p.getNumJoints(body, physicsClientId=client))
    ]


@pytest.mark.parametrize("name", ["nicu", "suralp"])
def test_static_links_fold_into_the_base_where_they_were(name: str, tmp_path: Path) -> None:
    """Rays through the robot hit the same surfaces, at the same points, on the folded world as
    on the robot's own URDF; the links the software names are still there."""
    robot = load_robot(name)
    client = p.connect(p.DIRECT)
    try:
        original = _load(client, robot.urdf_path)
        folded = _load(client, write_world_urdf(robot, None, tmp_path))
        assert len(_links(client, folded)) < len(_links(client, original))
        assert robot.hand_link in _links(client, folded)
        if robot.camera is not None:
            assert robot.camera.link in _links(client, folded)
        rng = np.random.default_rng(3)
        starts = rng.uniform(-1.0, 1.0, (400, 3))
        ends = -starts + rng.normal(0.0, 0.1, (400, 3))
        hits = []
        for body, other in ((original, folded), (folded, original)):  # one at a time
            p.resetBasePositionAndOrientation(
                other, [0, 0, 50], [0, 0, 0, 1], physicsClientId=client
            )
            p.resetBasePositionAndOrientation(body, [0, 0, 0], [0, 0, 0, 1], physicsClientId=client)
            hits.append(p.rayTestBatch(starts.tolist(), ends.tolist(), physicsClientId=client))
        seen = [(a, b) for a, b in zip(*hits, strict=True) if a[0] >= 0 or b[0] >= 0]
        assert len(seen) > 100
        for a, b in seen:
            assert a[0] >= 0 and b[0] >= 0
            assert np.allclose(a[3], b[3], atol=1e-9)
    finally:
        p.disconnect(client)


def test_the_arm_moves_the_same_bit_for_bit_on_the_folded_world(tmp_path: Path) -> None:
    """Folding changes nothing the arm does until it touches a folded shape."""
    robot = load_robot("nicu")
    states = []
    for path in (_welded_copy(robot, tmp_path), write_world_urdf(robot, None, tmp_path)):
        client = p.connect(p.DIRECT)
        try:
            p.setPhysicsEngineParameter(
                fixedTimeStep=0.004, deterministicOverlappingPairs=1, physicsClientId=client
            )
            p.setGravity(0, 0, -9.81, physicsClientId=client)
            body = _load(client, path)
            names = {
                p.getJointInfo(body, i, physicsClientId=client)[1].decode(): i
                for i in range(p.getNumJoints(body, physicsClientId=client))
            }
            indices = [names[joint.urdf_joint] for joint in robot.joints]
            trace = []
            for target in (-0.4, -0.2, -0.5):
                p.setJointMotorControlArray(
                    body,
                    indices,
                    p.POSITION_CONTROL,
                    targetPositions=[target] * len(indices),
                    forces=[3.0] * len(indices),
                    physicsClientId=client,
                )
                for _ in range(60):
                    p.stepSimulation(physicsClientId=client)
                    joint_states = p.getJointStates(body, indices, physicsClientId=client)
                    trace.append([value for state in joint_states for value in state[:2]])
            assert not p.getContactPoints(body, body, physicsClientId=client)
            states.append(np.array(trace))
        finally:
            p.disconnect(client)
    assert np.ptp(states[0][:, 0]) > 0.1  # it moved
    assert np.array_equal(states[0], states[1])
