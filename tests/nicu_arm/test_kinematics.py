"""URDF forward kinematics in numpy agrees with PyBullet; the shipped robot models are complete."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Iterator

import numpy as np
import pybullet as p
import pytest
from hypothesis import given
from hypothesis import strategies as st

from hal.errors import ConfigError
from nicu_arm.kinematics import Kinematics, rpy_matrix, rpy_of_matrix
from nicu_arm.robot_config import RobotConfig, known_robots, load_robot
from urdf import URDF_DIR

ROBOTS = known_robots()


@pytest.fixture(params=ROBOTS)
def robot(request: pytest.FixtureRequest) -> RobotConfig:
    return load_robot(request.param)


@pytest.fixture
def world(robot: RobotConfig) -> Iterator[tuple[int, int]]:
    """A DIRECT PyBullet client with the robot loaded on a fixed base: (client, body)."""
    client = p.connect(p.DIRECT)
    body = p.loadURDF(str(robot.urdf_path), useFixedBase=True, physicsClientId=client)
    yield client, body
    p.disconnect(client)


def _indices(client: int, body: int) -> tuple[dict[str, int], dict[str, int]]:
    """PyBullet joint indices by joint name and link indices by link name (root link: -1)."""
    joints, links = {}, {p.getBodyInfo(body, physicsClientId=client)[0].decode(): -1}
    for index in range(p.getNumJoints(body, physicsClientId=client)):
        info = p.getJointInfo(body, index, physicsClientId=client)
        joints[info[1].decode()] = index
        links[info[12].decode()] = index
    return joints, links


def _pybullet_tip_in_base(
    client: int, body: int, base: int, tip: int
) -> tuple[np.ndarray, np.ndarray]:
    """The tip's URDF link frame in the base's URDF link frame: (position (3,), rotation (3, 3)).

    PyBullet reports a link's URDF frame as getLinkState()[4:6] but the root link only through
    its inertial frame, so the root's link frame is recovered with its local inertial offset.
    """

    def link_frame(link: int) -> tuple[tuple[float, ...], tuple[float, ...]]:
        if link >= 0:
            state = p.getLinkState(
                body, link, computeForwardKinematics=True, physicsClientId=client
            )
            return state[4], state[5]
        com_pos, com_orn = p.getBasePositionAndOrientation(body, physicsClientId=client)
        inertial = p.getDynamicsInfo(body, -1, physicsClientId=client)
        local_pos, local_orn = p.invertTransform(inertial[3], inertial[4])
        return p.multiplyTransforms(com_pos, com_orn, local_pos, local_orn)

    base_pos, base_orn = link_frame(base)
    tip_pos, tip_orn = link_frame(tip)
    inv_pos, inv_orn = p.invertTransform(base_pos, base_orn)
    pos, orn = p.multiplyTransforms(inv_pos, inv_orn, tip_pos, tip_orn)
    rotation = np.reshape(p.getMatrixFromQuaternion(orn), (3, 3))
    return np.array(pos), rotation


# PyBullet reports link states in single precision (a quaternion component of sin(0.15) comes back
# as float32(sin(0.15))): measured agreement is 3e-8 m in position and 7e-7 per rotation-matrix
# entry over 1000 random postures per robot. Exactness in double precision is checked against
# closed-form chains below.
POSITION_ATOL = 1e-7  # m
ROTATION_ATOL = 2e-6


def test_forward_matches_pybullet(robot: RobotConfig, world: tuple[int, int]) -> None:
    """Every servo joint of the hand chain at random within its limits: FK equals PyBullet."""
    client, body = world
    joints, links = _indices(client, body)
    chain = Kinematics.from_urdf(robot.urdf_path, robot.base_link, robot.hand_link, [])
    servo = [j for j in robot.joints if j.urdf_joint in chain.chain_joint_names]
    names = [j.urdf_joint for j in servo]
    assert names == list(chain.chain_joint_names)
    kinematics = Kinematics.from_urdf(robot.urdf_path, robot.base_link, robot.hand_link, names)
    rng = np.random.default_rng(7)
    low = np.array([j.limits[0] for j in servo])
    high = np.array([j.limits[1] for j in servo])
    q = rng.uniform(low, high, size=(50, len(names)))
    frames = kinematics.forward_frames(q)
    for row, frame in zip(q, frames, strict=True):
        for name, value in zip(names, row, strict=True):
            p.resetJointState(body, joints[name], value, physicsClientId=client)
        position, rotation = _pybullet_tip_in_base(
            client, body, links[robot.base_link], links[robot.hand_link]
        )
        np.testing.assert_allclose(frame[:3, 3], position, rtol=0, atol=POSITION_ATOL)
        np.testing.assert_allclose(frame[:3, :3], rotation, rtol=0, atol=ROTATION_ATOL)


def _rot(axis: str, angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return {
        "x": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]),
        "y": np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
        "z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]),
    }[axis]


def test_nicu_right_arm_matches_closed_form() -> None:
    """NICU's documented right-arm geometry, composed by hand, equals the URDF FK to 1e-12 m."""
    kinematics = Kinematics.from_robot(
        load_robot("nicu"),
        ["r_arm_yaw", "r_shoulder_pitch", "r_shoulder_roll", "r_elbow", "r_wrist_roll"],
    )
    rng = np.random.default_rng(11)
    for yaw, pitch, roll, elbow, wrist in rng.uniform(-1.5, 1.5, size=(20, 5)):
        r_yaw = _rot("z", yaw)
        r_pitch = r_yaw @ _rot("y", pitch)
        r_roll = r_pitch @ _rot("x", roll)
        r_elbow = r_roll @ _rot("y", elbow)
        r_wrist = r_elbow @ _rot("z", wrist)
        hand = (
            np.array([-0.0205, -0.0525, 0.1075])
            + r_yaw @ [0, -0.022, 0]
            + r_pitch @ [0, -0.038, 0]
            + r_roll @ [0, 0, -0.1735]
            + r_elbow @ [0, 0, -0.126]
            + r_wrist @ [0, 0, -0.08]
        )
        q = [yaw, pitch, roll, elbow, wrist]
        np.testing.assert_allclose(kinematics.forward(q), hand, rtol=0, atol=1e-12)


def test_from_robot_holds_other_joints_at_home(robot: RobotConfig, world: tuple[int, int]) -> None:
    """The default joint space is the learn joints; the rest of the chain stays at home."""
    client, body = world
    joints, links = _indices(client, body)
    kinematics = Kinematics.from_robot(robot)
    assert kinematics.joint_names == tuple(j.urdf_joint for j in robot.learn_joints)
    assert kinematics.n_joints == len(robot.learn_joints)
    for joint in robot.joints:
        p.resetJointState(
            body, joints[joint.urdf_joint], robot.home[joint.name], physicsClientId=client
        )
    position, _ = _pybullet_tip_in_base(
        client, body, links[robot.base_link], links[robot.hand_link]
    )
    home = [robot.home[j.name] for j in robot.learn_joints]
    np.testing.assert_allclose(kinematics.forward(home), position, rtol=0, atol=POSITION_ATOL)


def test_batched_call_equals_per_row_calls(robot: RobotConfig) -> None:
    kinematics = Kinematics.from_robot(robot)
    rng = np.random.default_rng(3)
    q = rng.uniform(-1.0, 1.0, size=(20, kinematics.n_joints))
    batched = kinematics.forward(q)
    assert batched.shape == (20, 3)
    assert kinematics.forward(q[0]).shape == (3,)
    np.testing.assert_array_equal(batched, np.array([kinematics.forward(row) for row in q]))


def test_planar_arm_known_positions() -> None:
    """Hand computation for the 5 x 0.2 m planar arm: straight, and folded at joint 3."""
    kinematics = Kinematics.from_robot(load_robot("planar5"))
    np.testing.assert_allclose(kinematics.forward(np.zeros(5)), [1.0, 0.0, 0.0], atol=1e-12)
    folded = [np.pi / 2, 0.0, np.pi / 2, 0.0, 0.0]
    np.testing.assert_allclose(kinematics.forward(folded), [-0.6, 0.4, 0.0], atol=1e-12)


def test_wrong_shape_and_unknown_joint_are_rejected() -> None:
    robot = load_robot("nicu")
    kinematics = Kinematics.from_robot(robot)
    with pytest.raises(ValueError, match=r"\(4,\) or \(N, 4\)"):
        kinematics.forward(np.zeros(3))
    with pytest.raises(ConfigError, match="not a movable joint"):
        Kinematics.from_robot(robot, ["l_elbow"])
    with pytest.raises(ConfigError, match="not below"):
        Kinematics.from_urdf(robot.urdf_path, "r_hand", "base_link", [])


@pytest.mark.parametrize("urdf_file", sorted(URDF_DIR.glob("*.urdf")), ids=lambda f: f.stem)
def test_every_link_has_an_inertial(urdf_file: object) -> None:
    """A link without <inertial> weighs 1 kg in PyBullet; every link must state its mass."""
    root = ET.parse(urdf_file).getroot()
    links = root.findall("link")
    assert links
    for link in links:
        inertial = link.find("inertial")
        assert inertial is not None, f"link {link.get('name')} has no <inertial>"
        mass = inertial.find("mass")
        assert mass is not None and float(mass.get("value", "0")) > 0, link.get("name")


def test_robot_configs_match_their_urdf(robot: RobotConfig) -> None:
    """Servo joints are movable URDF joints; base and hand links exist; the hand is a chain tip."""
    root = ET.parse(robot.urdf_path).getroot()
    link_names = {link.get("name") for link in root.findall("link")}
    joint_types = {joint.get("name"): joint.get("type") for joint in root.findall("joint")}
    assert {robot.base_link, robot.hand_link} <= link_names
    for joint in robot.joints:
        assert joint_types.get(joint.urdf_joint) in ("revolute", "continuous", "prismatic")
    chain = Kinematics.from_urdf(robot.urdf_path, robot.base_link, robot.hand_link, [])
    learn = [j.urdf_joint for j in robot.learn_joints]
    assert learn
    assert set(learn) <= set(chain.chain_joint_names)


_ANGLE = st.floats(-np.pi, np.pi)


@given(_ANGLE, st.floats(-np.pi / 2, np.pi / 2), _ANGLE, st.floats(-1.0, 1.0))
def test_rpy_of_matrix_gives_back_the_rotation(
    roll: float, pitch: float, yaw: float, split: float
) -> None:
    """Also of a product of rotations (rounded entries) at or next to gimbal lock (pitch
    +-pi/2), where roll and yaw share an axis."""
    rotation = rpy_matrix(0.0, split, yaw) @ rpy_matrix(roll, pitch - split, 0.0)
    assert np.abs(rpy_matrix(*rpy_of_matrix(rotation)) - rotation).max() < 1e-14


def test_rpy_of_matrix_at_gimbal_lock() -> None:
    for pitch in (np.pi / 2, -np.pi / 2):
        rotation = rpy_matrix(0.0, pitch / 2, 0.4) @ rpy_matrix(-1.1, pitch / 2, 0.0)
        assert np.abs(rpy_matrix(*rpy_of_matrix(rotation)) - rotation).max() < 1e-14
