"""``nicu-arm calibrate``: find each joint's zero tick and range of motion, save, write EEPROM."""

from __future__ import annotations

import argparse
import math
import select
import sys
from collections.abc import Callable
from pathlib import Path
from typing import TextIO

from hal.bus import Bus
from nicu_arm.backends import SimBackend, backend_for
from nicu_arm.calibration import Calibration
from nicu_arm.calibration_procedure import JointSpan, calibrate, write_firmware_limits
from nicu_arm.cli.options import (
    add_port_arguments,
    add_robot_argument,
    add_world_arguments,
    robot_and_port,
    world_port,
)
from nicu_arm.errors import CalibrationError
from nicu_arm.paths import calibration_path
from nicu_arm.robot_config import RobotConfig
from nicu_arm.simulator import SimulatedPerson, is_sim_port

__all__ = ["TerminalGuide", "register", "run"]

_TABLE_REFRESH_S = 0.1


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = subparsers.add_parser(
        "calibrate",
        help="find each joint's zero tick and range of motion (torque off, moved by hand)",
        description=(
            "With torque off, the arm is placed in the zero pose (every URDF joint at 0; "
            "--render shows it) and each joint is moved through its whole range while the "
            "ticks are read over the bus. The result (zero tick, direction, min/max ticks per "
            "joint) is checked against the robot config, saved as YAML, and written to the "
            "servos' EEPROM as their goal limits (CW/CCW Angle Limits on Protocol 1.0, Min/Max "
            "Position Limits on 2.0) with Return Delay Time 0. On --backend sim "
            "a simulated person moves the joints and no input is needed."
        ),
    )
    add_robot_argument(parser)
    add_port_arguments(parser)
    add_world_arguments(parser, faults=False)
    parser.add_argument(
        "--calibration",
        type=Path,
        help="where to save (default: $NICU_ARM_HOME/calibration/ROBOT-BACKEND.yaml)",
    )
    parser.add_argument(
        "--render", type=Path, metavar="FILE.png", help="write a picture of the zero pose"
    )
    parser.add_argument(
        "--no-eeprom",
        action="store_true",
        help="save the calibration but do not write the goal limits to the servos",
    )
    parser.set_defaults(run=run)


def _format_table(robot: RobotConfig, spans: dict[str, JointSpan]) -> str:
    lines = [f"{'joint':<15} {'ID':>3} {'present':>7} {'min':>5} {'max':>5}"]
    for joint in robot.joints:
        span = spans[joint.name]
        lines.append(
            f"{joint.name:<15} {joint.servo_id:>3} {span.present:>7} {span.low:>5} {span.high:>5}"
        )
    return "\n".join(lines)


class TerminalGuide:
    """A person at the terminal moves the real arm; prompts go to ``out``, Enter is read from
    ``source`` (a terminal)."""

    def __init__(self, robot: RobotConfig, source: TextIO, out: TextIO) -> None:
        self._robot = robot
        self._source = source
        self._out = out

    def zero_pose(self) -> None:
        self._out.write(
            f"Torque is off. Place the arm in the zero pose: {self._robot.zero_pose}.\n"
            "Hold it there and press Enter. "
        )
        self._out.flush()
        self._source.readline()

    def sweep(self, sample: Callable[[], dict[str, JointSpan]]) -> None:
        self._out.write(
            "Now move every joint slowly to both ends of its range. Press Enter when done.\n"
        )
        lines = 0
        while True:
            table = _format_table(self._robot, sample())
            if lines:
                self._out.write(f"\x1b[{lines}F")  # back to the top of the previous table
            self._out.write(table + "\n")
            self._out.flush()
            lines = table.count("\n") + 1
            ready, _, _ = select.select([self._source], [], [], _TABLE_REFRESH_S)
            if ready:
                self._source.readline()
                return


def _summary(robot: RobotConfig, calibration: Calibration) -> str:
    lines = [f"{'joint':<15} {'ID':>3} {'zero':>5} {'dir':>3} {'min':>5} {'max':>5}  range (deg)"]
    for joint in robot.joints:
        j = calibration.joint(joint.name)
        low, high = j.range
        lines.append(
            f"{joint.name:<15} {j.servo_id:>3} {j.zero_tick:>5} {j.direction:>3} {j.min_tick:>5} "
            f"{j.max_tick:>5}  [{math.degrees(low):z.1f}, {math.degrees(high):z.1f}]"
        )
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    robot, port = robot_and_port(args)
    port = world_port(port, args)
    if args.render:
        from nicu_arm.simulator import render_pose  # PyBullet and matplotlib, only when drawing

        render_pose(robot, {j.urdf_joint: 0.0 for j in robot.joints}, args.render)
        print(f"zero pose: {robot.zero_pose} (picture: {args.render})")
    if not is_sim_port(port) and not sys.stdin.isatty():
        raise CalibrationError(
            "calibrating the real arm needs a person at a terminal to move it",
            hint="run this command interactively (or use --backend sim)",
        )
    with Bus.open(port, robot.bus.baudrate, protocol=robot.bus.protocol) as bus:
        backend = backend_for(robot, bus)
        guide: SimulatedPerson | TerminalGuide
        if isinstance(backend, SimBackend):
            guide = SimulatedPerson(robot, backend.simulator.pybullet_world())
        else:
            guide = TerminalGuide(robot, sys.stdin, sys.stdout)
        calibration = calibrate(robot, bus, guide, backend=backend.name)
        path = args.calibration or calibration_path(robot.name, backend.name)
        calibration.save(path)
        print(_summary(robot, calibration))
        print(f"saved {path}")
        if not args.no_eeprom:
            write_firmware_limits(robot, bus, calibration)
            limits = "CW/CCW Angle" if robot.bus.protocol == 1.0 else "Min/Max Position"
            print(f"wrote {limits} Limits and Return Delay Time 0 to every servo's EEPROM")
    return 0
