"""The world starts at rest: the limp arm has settled where it lies before a servo answers, so a
client never sees it collapse from its URDF pose. Through the real SDK on a ``sim:`` port."""

from __future__ import annotations

import logging
import math
from collections.abc import Iterator
from contextlib import contextmanager

import pytest

from hal.bus import Bus
from hal.control_table import control_table
from nicu_arm.robot_config import RobotConfig, known_robots, load_robot
from nicu_arm.simulator.hardware import SimPort, build_virtual_hardware
from nicu_arm.simulator.rest import REST_TOLERANCE_RAD, settle
from nicu_arm.simulator.spec import SERVOS, Servo


@contextmanager
def _robot(name: str, servo: Servo) -> Iterator[tuple[RobotConfig, Bus, SimPort]]:
    robot = load_robot(name)
    bus = Bus.open(f"sim:{name}?servo={servo}", robot.bus.baudrate, protocol=robot.bus.protocol)
    port = bus.port
    assert isinstance(port, SimPort)
    try:
        yield robot, bus, port
    finally:
        bus.close()


def _positions(robot: RobotConfig, bus: Bus) -> list[int]:
    return [bus.read(j.servo_id, control_table(j.model), "present_position") for j in robot.joints]


@pytest.mark.parametrize("servo", SERVOS)
@pytest.mark.parametrize("name", known_robots())
def test_the_first_present_position_is_where_the_limp_arm_stays(name: str, servo: Servo) -> None:
    """Nothing commanded: the first reads equal those 2 s later, within the tick a resting
    joint may sit on the edge of."""
    with _robot(name, servo) as (robot, bus, port):
        first = _positions(robot, bus)
        port.hardware.bus.wait(2.0)
        later = _positions(robot, bus)
    assert all(abs(a - b) <= 1 for a, b in zip(first, later, strict=True)), (first, later)


@pytest.mark.parametrize("servo", SERVOS)
def test_the_omx_has_fallen_before_its_servos_answer(servo: Servo) -> None:
    """The OMX does not rest at URDF zero (upper arm upright): the first read is where it fell,
    and torque on at once holds it there instead of whipping it back to URDF zero."""
    with _robot("omx", servo) as (robot, bus, port):
        first = _positions(robot, bus)
        fallen = [
            abs(tick - j.sim_mounting_offset) > 50
            for tick, j in zip(first, robot.joints, strict=True)
        ]
        assert any(fallen), first
        for joint in robot.joints:
            bus.write(joint.servo_id, control_table(joint.model), "torque_enable", 1)
        port.hardware.bus.wait(0.5)
        held = _positions(robot, bus)
    assert all(abs(a - b) <= 1 for a, b in zip(first, held, strict=True)), (first, held)


def test_a_world_that_does_not_come_to_rest_is_reported(caplog: pytest.LogCaptureFixture) -> None:
    """Bounded in simulated time: a world still moving at the limit is logged, and its clock
    starts at 0 all the same (the pendulum released at -90 degrees on the ideal motor swings for
    seconds)."""
    with build_virtual_hardware(load_robot("pendulum-mx64"), servo="ideal") as hardware:
        world = hardware.pybullet_world()
        world.set_joint_angles({"shaft": -math.pi / 2})
        with caplog.at_level(logging.WARNING, logger="nicu_arm.simulator.world"):
            stepped = settle(world, limit=0.6)
        assert stepped == pytest.approx(0.6)
        assert world.time == 0.0
    assert "not at rest after 0.6 s of simulated time: joint shaft" in caplog.text


@pytest.mark.parametrize("servo", SERVOS)
def test_a_world_at_rest_steps_one_window(servo: Servo) -> None:
    """A world already at rest (the pendulum hanging) costs one window of simulated time."""
    with build_virtual_hardware(load_robot("pendulum-mx64"), servo=servo) as hardware:
        world = hardware.pybullet_world()
        before = world.joint_angle("shaft")
        assert settle(world, window=0.2) == pytest.approx(0.2)
        world.advance(1.0)
        assert abs(world.joint_angle("shaft") - before) <= REST_TOLERANCE_RAD
