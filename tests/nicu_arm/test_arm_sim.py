"""The Arm on the simulator: calibration finds the hidden offsets, moves obey the safety layer."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from hal.control_table import control_table
from nicu_arm.backends import Session, open_session
from nicu_arm.errors import CollisionError, OperatingModeError, SafetyLimitError
from nicu_arm.robot_config import RobotConfig, load_robot
from nicu_arm.sensors.kinematic import KinematicHandSensor
from nicu_arm.simulator.spec import SERVOS, Servo
from tests.support.resting import commanded_tolerance

TICK = 2 * math.pi / 4096


@pytest.fixture(params=["nicu", "nicu-mx2"])
def nicu(request: pytest.FixtureRequest) -> RobotConfig:
    """NICU on Protocol 1.0 and on MX(2.0) firmware (Protocol 2.0): the same arm above the bus."""
    return load_robot(request.param)


@pytest.fixture
def servo() -> Servo:
    """The simulator's motor (the default; tests that depend on it run on both)."""
    return SERVOS[0]


@pytest.fixture
def session(
    nicu: RobotConfig, servo: Servo, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> Iterator[Session]:
    monkeypatch.setenv("NICU_ARM_HOME", str(tmp_path))
    with open_session(nicu, f"sim:{nicu.name}?servo={servo}") as opened:
        yield opened


def home(robot: RobotConfig) -> np.ndarray:
    return np.array([robot.home[j.name] for j in robot.joints])


@pytest.mark.parametrize("servo", SERVOS)
def test_first_sim_session_calibrates_and_recovers_the_hidden_offsets(
    session: Session, nicu: RobotConfig, tmp_path: Path
) -> None:
    """Offsets recovered exactly; a commanded angle then equals the world's at rest within a
    tick on the ideal motor, within the band its load lets the DC motor rest in (a move ends when
    no servo reads Moving, which on the DC motor may leave a joint creeping below the Moving
    flag's 0.05 rad/s for a while: the world is read after it has come to rest)."""
    assert session.calibration_file == tmp_path / "calibration" / f"{nicu.name}-sim.yaml"
    assert session.calibration_file.is_file()
    for joint in nicu.joints:
        assert session.calibration.joint(joint.name).zero_tick == joint.sim_mounting_offset
    world = session.simulator.pybullet_world()
    rng = np.random.default_rng(3)
    limits = session.arm.policy.limits
    for _ in range(3):
        target = rng.uniform(limits[:, 0], limits[:, 1])
        try:
            session.arm.move(target)
        except CollisionError:
            continue
        session.simulator.bus.wait(1.0)
        for joint, angle in zip(nicu.joints, target, strict=True):
            tolerance = commanded_tolerance(world.joints[joint.urdf_joint])
            assert abs(world.joint_angle(joint.urdf_joint) - angle) <= tolerance, joint.name


def test_move_reports_the_hand_and_matches_kinematics(session: Session, nicu: RobotConfig) -> None:
    result = session.arm.move(home(nicu))
    sensed = KinematicHandSensor(nicu).hand_position(result.joints)
    assert np.linalg.norm(result.position - sensed) < 1e-3
    assert np.linalg.norm(session.arm.hand_position() - result.position) < 1e-3
    assert result.waypoints >= 2  # hanging to home is larger than one max step
    assert not result.saturated.any()


def test_out_of_range_user_target_is_rejected_and_nothing_moves(
    session: Session, nicu: RobotConfig
) -> None:
    session.arm.move(home(nicu))
    before = session.arm.read_joints()
    target = home(nicu)
    target[0] = math.radians(80)
    with pytest.raises(SafetyLimitError, match=r"arm_yaw 80\.0 deg outside"):
        session.arm.move(target)
    assert np.allclose(session.arm.read_joints(), before, atol=2 * TICK)


@pytest.mark.parametrize("servo", SERVOS)
def test_exploration_target_is_saturated_with_a_flag(session: Session, nicu: RobotConfig) -> None:
    target = home(nicu)
    target[3] = math.radians(-200)
    result = session.arm.move(target, limits="saturate")
    assert result.saturated.tolist() == [False, False, False, True, False, False]
    elbow = session.simulator.pybullet_world().joints[nicu.joints[3].urdf_joint]
    tolerance = commanded_tolerance(elbow, ticks=2)
    assert result.joints[3] == pytest.approx(session.arm.policy.limits[3, 0], abs=tolerance)


def test_collision_check_rejects_the_arm_inside_the_chest(session: Session) -> None:
    # inside the limits the arm keeps clear of the body (tests/nicu_arm/test_urdf_models.py), so the
    # checker is asked directly: shoulder roll inward swings the upper arm into the chest
    policy = session.arm.policy
    policy.check_collisions([np.array([0.0, -0.6, -0.8, -0.8, 0.0, 0.0])])
    with pytest.raises(CollisionError, match="base_link/r_upper_arm"):
        policy.check_collisions([np.array([0.0, 0.0, 0.5, 0.0, 0.0, 0.0])])


def test_session_leaves_the_arm_limp(
    nicu: RobotConfig, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("NICU_ARM_HOME", str(tmp_path))
    with open_session(nicu, f"sim:{nicu.name}") as opened:
        opened.arm.move(home(nicu))
        servos = opened.simulator.bus.servos
        assert all(s.register_value("torque_enable") == 1 for s in servos)
    assert all(s.register_value("torque_enable") == 0 for s in servos)


def test_servo_registers_read_after_the_simulator_closes(
    nicu: RobotConfig, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("NICU_ARM_HOME", str(tmp_path))
    with open_session(nicu, f"sim:{nicu.name}") as opened:
        opened.arm.move(home(nicu))
        bus = opened.simulator.bus
    assert opened.simulator.pybullet_world().closed
    bus.elapse(0.05)  # the wire's clock runs on, as for a port still waiting for bytes
    servo = bus.servos[0]
    assert servo.register_value("torque_enable") == 0
    assert 0 <= servo.register_value("present_position") < 4096


def test_a_protocol_2_servo_outside_position_mode_is_refused(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("NICU_ARM_HOME", str(tmp_path))
    robot = load_robot("nicu-mx2")
    with open_session(robot, "sim:nicu-mx2") as opened:
        arm = opened.arm
        arm.torque_off()
        table = control_table("MX-64(2.0)")
        arm.bus.write(12, table, "operating_mode", 4)  # extended position
        with pytest.raises(
            OperatingModeError, match=r"servo 12 \(shoulder_pitch\) is in Operating Mode 4"
        ) as caught:
            arm.connect()
        assert (
            caught.value.hint is not None
            and "nicu-arm configure --robot nicu-mx2" in caught.value.hint
        )


@pytest.mark.parametrize("servo", SERVOS)
def test_the_arm_moves_with_fast_sync_reads_when_the_config_asks(
    servo: Servo, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("NICU_ARM_HOME", str(tmp_path))
    robot = load_robot("omx")
    robot = dataclasses.replace(robot, bus=dataclasses.replace(robot.bus, fast_sync_read=True))
    with open_session(robot, f"sim:omx?servo={servo}") as opened:
        assert opened.arm.bus.fast_sync_read
        result = opened.arm.move(home(robot))
        world = opened.simulator.pybullet_world()
        for joint, angle, goal in zip(robot.joints, result.joints, home(robot), strict=True):
            tolerance = commanded_tolerance(world.joints[joint.urdf_joint], ticks=2)
            assert abs(angle - goal) <= tolerance, joint.name


def test_waits_that_only_move_the_clock_change_nothing(
    nicu: RobotConfig, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The simulator's arm lets the world and the firmware catch up at the next packet; with
    them stepped at every wait instead, the same moves end in the same readings, bit for bit."""
    monkeypatch.setenv("NICU_ARM_HOME", str(tmp_path))
    with open_session(nicu, f"sim:{nicu.name}"):
        pass  # calibrates: the arm of a calibrating session starts its first move elsewhere
    rng = np.random.default_rng(5)
    outcomes = []
    for eager in (False, True):
        with open_session(nicu, f"sim:{nicu.name}") as opened:
            bus = opened.simulator.bus
            if eager:
                opened.arm._wait = bus.wait
            bounds = opened.arm.policy.limits
            start = bus.now
            readings = []
            for _ in range(6):
                target = rng.uniform(bounds[:, 0], bounds[:, 1]) * 0.3 + home(nicu) * 0.7
                result = opened.arm.move(target)
                readings.append(np.concatenate([result.joints, result.position]))
            temperatures = opened.arm.temperatures()
            outcomes.append((np.array(readings), temperatures, bus.now - start))
        rng = np.random.default_rng(5)
    (lazy, lazy_heat, lazy_time), (eager_run, eager_heat, eager_time) = outcomes
    assert np.ptp(lazy[:, 0]) > 0.01  # it moved
    assert np.array_equal(lazy, eager_run)
    assert np.array_equal(lazy_heat, eager_heat) and math.isclose(lazy_time, eager_time)
