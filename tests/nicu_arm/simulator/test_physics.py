"""The PyBullet world behind the virtual servos: the MX motor law, limits, time and pictures.

Most tests use a two-link arm written to ``tmp_path`` (both joints about y, horizontal at zero, so
gravity loads them fully); the NICU tests use ``urdf/nicu.urdf`` and skip when it is missing.
Angles in radians; one tick is 2*pi/4096.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
import yaml

from firmware_config import ROBOTS_DIR
from hal.control_table import ServoPhysics, control_table
from hal.errors import NotConnectedError
from hal.virtual.joint_model import DriveCommand, JointModel, World
from nicu_arm.simulator.motor import PyBulletJoint, convergence_rate, stall_stiffness
from nicu_arm.simulator.pictures import CameraView, render_png
from nicu_arm.simulator.world import PyBulletWorld
from urdf import URDF_DIR

TICK = 2 * math.pi / 4096
MX64 = control_table("MX-64").physical
MX28 = control_table("MX-28").physical
NICU_URDF = URDF_DIR / "nicu.urdf"
needs_nicu = pytest.mark.skipif(not NICU_URDF.is_file(), reason="urdf/nicu.urdf not written yet")

TWO_LINK = """<?xml version="1.0"?>
<robot name="two_link">
  <link name="base_link">
    <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
    <collision><origin xyz="0 0 -0.1"/><geometry><box size="0.05 0.05 0.1"/></geometry></collision>
  </link>
  <link name="upper">
    <inertial><origin xyz="0.1 0 0"/><mass value="0.3"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial>
    <visual><origin xyz="0.1 0 0"/><geometry><box size="0.2 0.03 0.03"/></geometry></visual>
    <collision><origin xyz="0.1 0 0"/><geometry><box size="0.18 0.03 0.03"/></geometry></collision>
  </link>
  <link name="fore">
    <inertial><origin xyz="0.075 0 0"/><mass value="0.2"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="4e-4" iyz="0" izz="4e-4"/></inertial>
    <visual><origin xyz="0.075 0 0"/><geometry><box size="0.15 0.03 0.03"/></geometry></visual>
    <collision><origin xyz="0.075 0 0"/><geometry><box size="0.13 0.03 0.03"/></geometry>
    </collision>
  </link>
  <link name="tip">
    <inertial><mass value="0.001"/>
      <inertia ixx="1e-8" ixy="0" ixz="0" iyy="1e-8" iyz="0" izz="1e-8"/></inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base_link"/><child link="upper"/><axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="6" velocity="6.6"/><dynamics damping="0.1"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper"/><child link="fore"/><origin xyz="0.2 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" effort="6" velocity="6.6"/><dynamics damping="0.1"/>
  </joint>
  <joint name="tip_fixed" type="fixed">
    <parent link="fore"/><child link="tip"/><origin xyz="0.15 0 0"/>
  </joint>
</robot>
"""


def drive(
    goal: float,
    *,
    physics: ServoPhysics = MX64,
    torque_enabled: bool = True,
    max_speed: float | None = None,
    torque_limit: int = 1023,
    p_gain: int = 32,
) -> DriveCommand:
    """A drive command like the firmware sends: goal in shaft radians, Torque Limit in 0-1023."""
    no_load = physics.no_load_speed_rpm * 2 * math.pi / 60
    return DriveCommand(
        torque_enabled=torque_enabled,
        goal_angle=goal,
        max_speed=no_load if max_speed is None else max_speed,
        max_torque=torque_limit / 1023 * physics.stall_torque_nm,
        p_gain=p_gain,
        i_gain=0,
        d_gain=0,
    )


def shaft(ticks: float) -> float:
    return ticks * TICK


@pytest.fixture
def two_link_urdf(tmp_path: Path) -> Path:
    path = tmp_path / "two_link.urdf"
    path.write_text(TWO_LINK)
    return path


@pytest.fixture
def world(two_link_urdf: Path) -> Iterator[PyBulletWorld]:
    with PyBulletWorld(two_link_urdf) as w:
        yield w


def arm(w: PyBulletWorld) -> tuple[PyBulletJoint, PyBulletJoint]:
    """Both joints of the two-link arm: direction +1, tick 2048 at URDF zero (horizontal)."""
    return (
        w.add_joint("shoulder", 1, 2048, MX64, shaft(2048)),
        w.add_joint("elbow", 1, 2048, MX64, shaft(2048)),
    )


def test_implements_the_seam(world: PyBulletWorld) -> None:
    shoulder, _ = arm(world)
    seam_world: World = world  # checked by mypy: the seam's protocols are not runtime-checkable
    seam_joint: JointModel = shoulder
    seam_world.advance(0.01)
    assert seam_joint.state().angle == shoulder.state().angle


def test_reaches_the_goal_within_a_tick_and_holds_it_against_gravity(
    world: PyBulletWorld,
) -> None:
    shoulder, elbow = arm(world)
    shoulder.command(drive(shaft(2048 + 200)))
    elbow.command(drive(shaft(2048 - 100)))
    world.advance(0.5)
    for joint, goal in ((shoulder, 2248), (elbow, 1948)):
        state = joint.state()
        assert abs(state.angle - shaft(goal)) <= TICK
        assert not state.moving
    # Still there after 2 s more, holding the arm's weight (~0.8 N*m at the shoulder).
    world.advance(2.0)
    state = shoulder.state()
    assert abs(state.angle - shaft(2248)) <= TICK
    assert abs(state.velocity) < 0.01
    assert 0.5 < abs(state.torque) < 1.2


def test_moving_while_travelling_then_not(world: PyBulletWorld) -> None:
    shoulder, elbow = arm(world)
    elbow.command(drive(shaft(2048)))
    shoulder.command(drive(shaft(2048)))
    world.advance(0.3)
    shoulder.command(drive(shaft(2048 + 400)))
    world.advance(0.01)
    assert shoulder.state().moving
    world.advance(0.5)
    assert not shoulder.state().moving


def test_moving_speed_caps_the_velocity(world: PyBulletWorld) -> None:
    shoulder, elbow = arm(world)
    elbow.command(drive(shaft(2048)))
    shoulder.command(drive(shaft(2048)))
    world.advance(0.3)
    cap = 1.0
    shoulder.command(drive(shaft(2048) + 1.2, max_speed=cap))
    speeds = []
    for _ in range(1000):
        world.advance(world.time_step)
        speeds.append(abs(shoulder.state().velocity))
    assert max(speeds) <= cap * 1.05
    assert max(speeds) >= cap * 0.95
    assert abs(shoulder.state().angle - (shaft(2048) + 1.2)) <= TICK


def test_a_tiny_torque_limit_lets_the_arm_sag(world: PyBulletWorld) -> None:
    shoulder, elbow = arm(world)
    elbow.command(drive(shaft(2048)))
    shoulder.command(drive(shaft(2048), torque_limit=10))  # 0.06 N*m against ~0.8 N*m of load
    world.advance(0.5)
    # URDF +y rotation turns the arm's tip down (towards -z): gravity pulls the angle up.
    state = shoulder.state()
    assert state.angle - shaft(2048) > 0.5
    assert abs(state.torque) == pytest.approx(10 / 1023 * MX64.stall_torque_nm, rel=0.02)


def test_torque_off_is_limp(world: PyBulletWorld) -> None:
    shoulder, elbow = arm(world)
    shoulder.command(drive(shaft(2048)))
    elbow.command(drive(shaft(2048)))
    world.advance(0.3)
    shoulder.command(drive(shaft(2048), torque_enabled=False))
    world.advance(0.5)
    state = shoulder.state()
    assert state.angle - shaft(2048) > 0.5
    assert state.torque == 0.0
    assert not state.moving  # no goal being executed
    # P = 0 drives nothing either.
    shoulder.command(drive(shaft(2048), p_gain=0))
    world.advance(0.5)
    assert shoulder.state().angle - shaft(2048) > 0.5


def test_starts_limp_at_the_initial_angle(world: PyBulletWorld) -> None:
    shoulder = world.add_joint("shoulder", 1, 2048, MX64, shaft(2048 + 100))
    assert shoulder.state().angle == pytest.approx(shaft(2148))
    assert world.joint_angle("shoulder") == pytest.approx(shaft(100))
    world.advance(0.3)
    assert shoulder.state().angle > shaft(2148) + 0.1


def test_direction_and_mounting_offset(world: PyBulletWorld) -> None:
    offset = 1990
    shoulder = world.add_joint("shoulder", -1, offset, MX64, shaft(offset))
    elbow = world.add_joint("elbow", 1, 2048, MX28, shaft(2048))
    assert world.joint_angle("shoulder") == pytest.approx(0.0)
    elbow.command(drive(shaft(2048), physics=MX28))
    shoulder.command(drive(shaft(offset + 300)))
    world.advance(0.5)
    # q = direction * (shaft - offset * 2pi/4096)
    assert world.joint_angle("shoulder") == pytest.approx(-shaft(300), abs=TICK)
    assert shoulder.state().angle == pytest.approx(shaft(offset + 300), abs=TICK)
    assert shoulder.joint_angle(shaft(offset + 300)) == pytest.approx(-shaft(300))
    assert shoulder.shaft_angle(-shaft(300)) == pytest.approx(shaft(offset + 300))
    # Velocity and torque come back in shaft terms too: the URDF angle falls while ticks rise.
    shoulder.command(drive(shaft(offset + 600), max_speed=2.0))
    world.advance(0.05)
    assert shoulder.state().velocity == pytest.approx(2.0, rel=0.05)
    world.set_joint_angles({"shoulder": 0.0})
    assert shoulder.state().angle == pytest.approx(shaft(offset))


def test_a_goal_beyond_the_urdf_limit_stops_at_the_limit(world: PyBulletWorld) -> None:
    shoulder, elbow = arm(world)
    shoulder.command(drive(shaft(2048)))
    elbow.command(drive(shaft(2048) + 3.0))  # URDF upper limit 2.0
    world.advance(1.0)
    assert world.joint_angle("elbow") == pytest.approx(2.0, abs=0.01)
    assert elbow.state().moving


def test_same_commands_give_bit_identical_states(two_link_urdf: Path) -> None:
    def run() -> list[tuple[float, ...]]:
        with PyBulletWorld(two_link_urdf) as w:
            shoulder, elbow = arm(w)
            trace: list[tuple[float, ...]] = []
            for k in range(30):
                shoulder.command(drive(shaft(2048 + 40 * math.sin(k))))
                elbow.command(drive(shaft(2048 - 25 * k), max_speed=3.0, torque_limit=600))
                for _ in range(37):
                    w.advance(0.0001)  # bus traffic: 0.1 ms at a time
                w.advance(0.013)
                for joint in (shoulder, elbow):
                    s = joint.state()
                    trace.append((s.angle, s.velocity, s.torque, float(s.moving)))
                trace.append(tuple(w.link_position("tip")))
            return trace

    assert run() == run()


def test_advance_steps_whole_time_steps_only(world: PyBulletWorld) -> None:
    step = world.time_step
    for _ in range(19):
        world.advance(step / 10)
    assert world.time == pytest.approx(step)
    world.advance(step / 10)
    assert world.time == pytest.approx(2 * step)
    world.advance(0.0)
    with pytest.raises(ValueError, match="forward"):
        world.advance(-1e-3)


def test_pushing_into_an_obstacle_gives_the_torque_limit(world: PyBulletWorld) -> None:
    shoulder, elbow = arm(world)
    elbow.command(drive(shaft(2048)))
    shoulder.command(drive(shaft(2048)))
    world.advance(0.3)
    # A box above the arm at x ~ 0.25 m; lifting the arm (URDF angle down) drives it into the box.
    world.add_obstacle((0.25, 0.0, 0.08), (0.03, 0.1, 0.03))
    limit = 500
    shoulder.command(drive(shaft(2048) - 1.0, torque_limit=limit))
    world.advance(1.0)
    state = shoulder.state()
    assert state.angle > shaft(2048) - 0.6  # stopped by the box
    assert abs(state.torque) == pytest.approx(limit / 1023 * MX64.stall_torque_nm, rel=0.02)
    assert state.moving


def test_set_joint_angles_checks_limits_and_keeps_goals(world: PyBulletWorld) -> None:
    shoulder, elbow = arm(world)
    shoulder.command(drive(shaft(2048)))
    elbow.command(drive(shaft(2048)))
    world.advance(0.2)
    with pytest.raises(ValueError, match="outside its URDF limits"):
        world.set_joint_angles({"elbow": 2.5})
    world.set_joint_angles({"elbow": 0.5})
    assert world.joint_angle("elbow") == pytest.approx(0.5)
    world.advance(0.5)  # torque on: back to the goal
    assert elbow.state().angle == pytest.approx(shaft(2048), abs=TICK)
    with pytest.raises(KeyError, match="no movable joint"):
        world.joint_angle("tip_fixed")


def test_link_positions(world: PyBulletWorld) -> None:
    arm(world)
    np.testing.assert_allclose(world.link_position("base_link"), [0, 0, 0], atol=1e-9)
    np.testing.assert_allclose(world.link_position("tip"), [0.35, 0, 0], atol=1e-6)
    world.set_joint_angles({"shoulder": math.pi / 2, "elbow": 0.0})
    np.testing.assert_allclose(world.link_position("tip"), [0, 0, -0.35], atol=1e-6)
    with pytest.raises(KeyError, match="no link"):
        world.link_position("hand")


def test_gains_map_to_documented_units() -> None:
    assert stall_stiffness(MX64, 32) == pytest.approx(6.0 * 32 / 256 * 4096 / (2 * math.pi))
    assert 480 < stall_stiffness(MX64, 32) < 500
    assert 530 < convergence_rate(MX64, 32) < 545
    assert convergence_rate(MX64, 64) == pytest.approx(2 * convergence_rate(MX64, 32))


def test_render_writes_a_png(world: PyBulletWorld, tmp_path: Path) -> None:
    arm(world)
    view = CameraView(target=(0.15, 0, 0), distance=0.8)
    out = render_png(world, tmp_path / "arm.png", 64, 48, view)
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    assert int.from_bytes(data[16:20], "big") == 64
    assert int.from_bytes(data[20:24], "big") == 48


def test_gui_needs_a_display(two_link_urdf: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    with pytest.raises(NotConnectedError, match="DISPLAY"):
        PyBulletWorld(two_link_urdf, gui=True)


def test_rejects_bad_arguments(two_link_urdf: Path, tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError):
        PyBulletWorld(tmp_path / "missing.urdf")
    with PyBulletWorld(two_link_urdf) as w:
        with pytest.raises(ValueError, match="direction"):
            w.add_joint("shoulder", 2, 2048, MX64, shaft(2048))
        w.add_joint("shoulder", 1, 2048, MX64, shaft(2048))
        with pytest.raises(ValueError, match="already"):
            w.add_joint("shoulder", 1, 2048, MX64, shaft(2048))
    assert w.closed
    w.close()


# -- NICU ----------------------------------------------------------------------------------------


def nicu_world() -> tuple[PyBulletWorld, dict[str, PyBulletJoint], dict[str, int]]:
    """The NICU right arm from its robot config, torque on at the home pose (goals in ticks)."""
    config = yaml.safe_load((ROBOTS_DIR / "nicu.yaml").read_text())
    world = PyBulletWorld(NICU_URDF)
    joints: dict[str, PyBulletJoint] = {}
    goals: dict[str, int] = {}
    for j in config["joints"]:
        physics = control_table(j["model"]).physical
        q = math.radians(config["home_deg"][j["name"]])
        ticks = round(j["direction"] * q / TICK + j["sim_mounting_offset"])
        joint = world.add_joint(
            j["urdf_joint"], j["direction"], j["sim_mounting_offset"], physics, shaft(ticks)
        )
        joint.command(drive(shaft(ticks), physics=physics, torque_limit=800))
        joints[j["name"]], goals[j["name"]] = joint, ticks
    return world, joints, goals


@needs_nicu
def test_nicu_holds_the_home_pose_against_gravity_at_p32() -> None:
    world, joints, goals = nicu_world()
    with world:
        world.advance(1.0)
        for name, joint in joints.items():
            state = joint.state()
            assert abs(state.angle - shaft(goals[name])) <= TICK, name
            assert not state.moving, name
        assert abs(joints["shoulder_pitch"].state().torque) > 0.2  # it is carrying the arm
        # The left arm (no servos) stays where it was loaded.
        assert world.joint_angle("l_elbow") == pytest.approx(0.0, abs=1e-3)


@needs_nicu
def test_nicu_hand_moves_with_the_elbow() -> None:
    world, joints, goals = nicu_world()
    with world:
        world.advance(0.5)
        before = world.link_position("r_hand")
        elbow = joints["elbow"]
        # elbow direction -1: more ticks = more flexion (URDF angle more negative)
        elbow.command(drive(shaft(goals["elbow"] + 200), torque_limit=800))
        world.advance(0.5)
        assert abs(elbow.state().angle - shaft(goals["elbow"] + 200)) <= TICK
        moved = float(np.linalg.norm(world.link_position("r_hand") - before))
        assert 0.02 < moved < 0.1  # 200 ticks = 17.6 degrees on a ~0.2 m forearm + hand


def test_backlash_lets_the_link_rest_half_the_play_off_on_the_loaded_side(
    world: PyBulletWorld,
) -> None:
    play = math.radians(2.0)
    shoulder = world.add_joint("shoulder", 1, 2048, MX64, shaft(2048), backlash=play)
    elbow = world.add_joint("elbow", 1, 2048, MX64, shaft(2048))
    elbow.command(drive(shaft(2048)))
    offsets = []
    for goal_deg in (30.0, 130.0):  # gravity pulls the arm one way, then (past straight down) back
        goal = shaft(2048) + math.radians(goal_deg)
        shoulder.command(drive(goal))
        world.advance(1.0)
        state = shoulder.state()
        assert abs(state.angle - goal) <= TICK  # the servo reads its goal ...
        assert not state.moving
        link = world.joint_angle("shoulder")  # ... while the link rests half the play away
        offset = link - math.radians(goal_deg)
        assert abs(abs(offset) - play / 2) < 2 * TICK
        assert math.copysign(1.0, offset) == -math.copysign(1.0, state.torque)  # on the load's side
        offsets.append(offset)
    assert offsets[0] * offsets[1] < 0


def test_the_root_link_is_at_its_urdf_frame_not_its_centre_of_mass() -> None:
    with PyBulletWorld(NICU_URDF) as w:  # NICU's base_link has its centre of mass off its origin
        np.testing.assert_allclose(w.link_position(w.base_link), [0, 0, 0], atol=1e-9)
        np.testing.assert_allclose(w.link_pose(w.base_link), np.eye(4), atol=1e-9)
