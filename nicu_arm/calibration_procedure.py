"""The calibration procedure: find each joint's zero tick and range of motion on the bus.

With torque off, somebody (a person at the real arm, or the simulated person on the simulator)
first places the arm in the zero pose (every URDF joint at 0) and then moves each joint through
its whole range. The procedure reads the ticks over the bus throughout; it never needs a model of
the arm. Afterwards the result is checked against the robot config, and can be written to the
servos' EEPROM as their goal limits (CW/CCW Angle Limit on Protocol 1.0, Min/Max Position Limit
on 2.0) so the firmware enforces the limits too.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

from hal.bus import Bus
from hal.control_table import control_table
from hal.register_roles import roles_for
from nicu_arm.calibration import Calibration, JointCalibration
from nicu_arm.errors import CalibrationError
from nicu_arm.robot_config import RobotConfig

__all__ = [
    "CalibrationGuide",
    "JointSpan",
    "calibrate",
    "read_ticks",
    "write_firmware_limits",
]


class CalibrationGuide(Protocol):
    """Whoever moves the limp arm during calibration."""

    def zero_pose(self) -> None:
        """Bring the arm into the zero pose; return once it is there."""

    def sweep(self, sample: Callable[[], dict[str, JointSpan]]) -> None:
        """Move every joint through its range, calling ``sample`` often; return when done."""


@dataclass
class JointSpan:
    """Ticks seen for one joint so far: the present one and the extremes."""

    present: int
    low: int
    high: int

    def see(self, ticks: int) -> None:
        self.present = ticks
        self.low = min(self.low, ticks)
        self.high = max(self.high, ticks)


def read_ticks(robot: RobotConfig, bus: Bus) -> dict[str, int]:
    """Present Position (ticks) of every joint of ``robot``, in one bulk read."""
    requests = {j.servo_id: (control_table(j.model), ["present_position"]) for j in robot.joints}
    values = bus.bulk_read(requests)
    return {j.name: values[j.servo_id]["present_position"] for j in robot.joints}


def _torque_off(robot: RobotConfig, bus: Bus) -> None:
    tables = {j.servo_id: control_table(j.model) for j in robot.joints}
    bus.sync_write(tables, "torque_enable", {j.servo_id: 0 for j in robot.joints})


def calibrate(robot: RobotConfig, bus: Bus, guide: CalibrationGuide, backend: str) -> Calibration:
    """Run the procedure with ``guide`` moving the arm; returns the checked calibration.

    Raises :class:`CalibrationError` when a measured range is smaller than the config's limits
    or the zero pose lies outside the measured range.
    """
    _torque_off(robot, bus)
    guide.zero_pose()
    zero = read_ticks(robot, bus)
    spans = {name: JointSpan(t, t, t) for name, t in zero.items()}

    def sample() -> dict[str, JointSpan]:
        for name, ticks in read_ticks(robot, bus).items():
            spans[name].see(ticks)
        return spans

    guide.sweep(sample)
    joints: dict[str, JointCalibration] = {}
    problems = []
    for joint in robot.joints:
        span = spans[joint.name]
        measured = JointCalibration(
            name=joint.name,
            servo_id=joint.servo_id,
            zero_tick=zero[joint.name],
            direction=joint.direction,
            min_tick=span.low,
            max_tick=span.high,
            ticks_per_revolution=control_table(joint.model).physical.ticks_per_revolution,
        )
        low, high = measured.range
        if not span.low <= measured.zero_tick <= span.high:
            problems.append(f"{joint.name}: the zero pose lies outside the measured range")
        elif low > joint.limits[0] + 1e-9 or high < joint.limits[1] - 1e-9:
            problems.append(
                f"{joint.name}: measured range [{math.degrees(low):.1f}, "
                f"{math.degrees(high):.1f}] deg is smaller than the config's limits "
                f"[{math.degrees(joint.limits[0]):.1f}, {math.degrees(joint.limits[1]):.1f}] deg"
                " (move the joint to both ends, or narrow limits_deg in the robot config)"
            )
        joints[joint.name] = measured
    if problems:
        raise CalibrationError("calibration rejected: " + "; ".join(problems))
    return Calibration(robot.name, backend, joints, created=Calibration.now())


def write_firmware_limits(robot: RobotConfig, bus: Bus, calibration: Calibration) -> None:
    """Write the goal limits (CW/CCW Angle Limit or Min/Max Position Limit: the robot's limits
    in ticks, rounded outward) and Return Delay Time 0 to every servo's EEPROM, with torque off,
    and read them back. Homing Offset (2.0) stays as it is: the calibration maps ticks."""
    _torque_off(robot, bus)
    for joint in robot.joints:
        table = control_table(joint.model)
        measured = calibration.joint(joint.name)
        ends = sorted(measured.ticks_at(angle) for angle in joint.limits)
        cw = max(measured.min_tick, math.floor(ends[0]))
        ccw = min(measured.max_tick, math.ceil(ends[1]))
        roles = roles_for(table)
        wanted = {roles.goal_low: cw, roles.goal_high: ccw, "return_delay_time": 0}
        for name, value in wanted.items():
            bus.write(joint.servo_id, table, name, value)
        read_back = bus.read_registers(joint.servo_id, table, list(wanted))
        if read_back != wanted:
            raise CalibrationError(
                f"servo {joint.servo_id} ({joint.name}) kept {read_back} after writing {wanted}: "
                "is its EEPROM locked (Lock = 1 on Protocol 1.0)? Power-cycle the servo and try "
                "again"
            )
