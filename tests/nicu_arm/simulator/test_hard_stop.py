"""A servo pushing against its joint's mechanical stop stalls there: Present Load at the torque
limit, then the overload shutdown after its hold time. Through the real SDK."""

from __future__ import annotations

import pytest

from hal.bus import Bus
from hal.control_table import control_table
from hal.errors import OverloadError
from hal.units import radians_to_ticks
from hal.virtual.port import open_virtual_port
from nicu_arm.robot_config import load_robot
from nicu_arm.simulator.hardware import build_virtual_hardware
from nicu_arm.simulator.spec import SERVOS, Servo
from tests.support.resting import TICK, commanded_tolerance


@pytest.mark.parametrize("servo", SERVOS)
def test_pushing_into_the_stop_reads_full_load_then_trips_overload(servo: Servo) -> None:
    robot = load_robot("nicu")
    joint = robot.joint("elbow")
    table = control_table(joint.model)
    elbow = joint.servo_id
    with build_virtual_hardware(robot, servo=servo) as hardware:
        bus = Bus(open_virtual_port(hardware.bus, robot.bus.baudrate), robot.bus.baudrate)
        upper = hardware.pybullet_world().joint_limits(joint.urdf_joint)[1]
        beyond = joint.sim_mounting_offset + radians_to_ticks(joint.direction * (upper + 0.3), 4096)
        bus.write(elbow, table, "goal_position", beyond)
        bus.write(elbow, table, "torque_enable", 1)
        hardware.bus.wait(0.5)  # reached the stop, pushing for less than the hold time
        load = bus.read(elbow, table, "present_load") & 0x3FF
        assert load >= 950  # 0.1 % units of the stall torque: at the Torque Limit (1023)
        assert bus.read(elbow, table, "torque_limit") > 0
        hardware.bus.wait(1.0)  # past the 1 s hold time
        try:
            bus.read(elbow, table, "torque_limit")
        except OverloadError as error:
            assert "overload" in str(error)
        else:
            raise AssertionError("the Overload bit was not raised")
        status = bus.read_status(elbow, table["torque_limit"].address, 2)
        assert int.from_bytes(status.data, "little") == 0  # the Shutdown mask cut the torque


@pytest.mark.parametrize("servo", SERVOS)
def test_a_goal_inside_the_range_is_reached_without_load(servo: Servo) -> None:
    """Reached within 2 ticks on the ideal motor; on the DC motor within the band its load lets
    it rest in (the position loop's sag and the gearbox friction)."""
    robot = load_robot("nicu")
    joint = robot.joint("elbow")
    table = control_table(joint.model)
    elbow = joint.servo_id
    with build_virtual_hardware(robot, servo=servo) as hardware:
        bus = Bus(open_virtual_port(hardware.bus, robot.bus.baudrate), robot.bus.baudrate)
        lower, _ = hardware.pybullet_world().joint_limits(joint.urdf_joint)
        inside = joint.sim_mounting_offset + radians_to_ticks(joint.direction * lower / 2, 4096)
        for other in robot.joints:  # the rest of the arm holds still, clear of the body
            if other is not joint:
                other_table = control_table(other.model)
                present = bus.read(other.servo_id, other_table, "present_position")
                bus.write(other.servo_id, other_table, "goal_position", present)
                bus.write(other.servo_id, other_table, "torque_enable", 1)
        bus.write(elbow, table, "goal_position", inside)
        bus.write(elbow, table, "torque_enable", 1)
        hardware.bus.wait(2.0)
        shaft = hardware.pybullet_world().joints[joint.urdf_joint]
        tolerance = commanded_tolerance(shaft, ticks=2) / TICK
        assert abs(bus.read(elbow, table, "present_position") - inside) <= tolerance
        assert bus.read(elbow, table, "present_load") & 0x3FF < 900  # gravity only, no stall
        assert bus.read(elbow, table, "torque_limit") > 0
