"""``nicu-arm status``: position, speed, load, voltage, temperature and errors of each servo.

The position is shown as the servo sees it (ticks, and shaft degrees: ticks x 360/4096) and as
every other command shows it, the URDF joint angle in degrees, through the backend's calibration
(``-`` without one)."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from hal.bus import Bus
from hal.errors import BusError, BusTimeoutError, StatusReturnLevelError, WrongModelError
from hal.servos import ServoStatus, servo_driver
from nicu_arm.calibration import Calibration, load_calibration
from nicu_arm.cli.options import (
    add_port_arguments,
    add_robot_argument,
    backend_of,
    robot_and_port,
)
from nicu_arm.errors import CalibrationError
from nicu_arm.paths import calibration_path
from nicu_arm.robot_config import JointConfig, RobotConfig

__all__ = ["register", "run"]

_HEADER = (
    f"{'joint':<15} {'ID':>3} {'model':<10} {'ticks':>5} {'servo°':>7} {'joint°':>7} "
    f"{'rad/s':>7} {'load %':>7} {'V':>5} {'°C':>4} {'torque':<6} errors"
)


def _joint_degrees(joint: JointConfig, ticks: int, calibration: Calibration | None) -> str:
    """The URDF joint angle at ``ticks``, degrees to 0.1, or ``-`` without a calibration."""
    if calibration is None or joint.name not in calibration.joints:
        return "-"
    return f"{math.degrees(calibration.joint(joint.name).to_radians(ticks)):z.1f}"


def _row(joint: JointConfig, status: ServoStatus, calibration: Calibration | None) -> str:
    torque = "off" if not status.torque_enabled else ("cut" if status.torque_limit == 0 else "on")
    joint_deg = _joint_degrees(joint, status.position_ticks, calibration)
    return (
        f"{joint.name:<15} {joint.servo_id:>3} {joint.model:<10} {status.position_ticks:>5} "
        f"{math.degrees(status.position_rad):>7.1f} {joint_deg:>7} {status.speed_rad_s:>7.2f} "
        f"{status.load_percent:>7.1f} {status.voltage_v:>5.1f} {status.temperature_c:>4.0f} "
        f"{torque:<6} {', '.join(status.errors) or '-'}"
    )


def _problem_row(joint: JointConfig, problem: str) -> str:
    return f"{joint.name:<15} {joint.servo_id:>3} {joint.model:<10} {problem}"


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = subparsers.add_parser(
        "status",
        help="show every servo of a robot: position, speed, load, voltage, temperature, errors",
        description=(
            "Read each servo of the robot config. Positions are shaft ticks, shaft degrees "
            "(servo°: ticks x 360/4096, 180 at the centre tick) and the URDF joint angle in "
            "degrees that every other command shows (joint°: through the calibration, - without "
            "one); speed in rad/s and load in percent of the stall torque, both counter-clockwise "
            "positive. Exit code 1 if any servo does not answer, is another model, or reports "
            "error bits."
        ),
    )
    add_port_arguments(parser)
    add_robot_argument(parser)
    parser.add_argument(
        "--baud", type=int, default=None, help="baud rate, bps (default: the robot config's)"
    )
    parser.add_argument(
        "--calibration",
        type=Path,
        help="calibration file for the joint angles (default: the backend's, if it exists)",
    )
    parser.set_defaults(run=run)


def _calibration(
    robot: RobotConfig, port: str, file: Path | None
) -> tuple[Calibration | None, str]:
    """The calibration in ``file`` or the backend's default file, or ``None`` and a note saying
    why and how to make one."""
    backend = backend_of(port)
    path = file if file is not None else calibration_path(robot.name, backend)
    if file is None and not path.is_file():
        where = "" if backend == "sim" else f" --port {port}"  # the simulator calibrates itself
        return None, (
            f"joint° needs a calibration, none at {path}: make one with "
            f"`nicu-arm calibrate --robot {robot.name}{where}`"
        )
    calibration = load_calibration(path)
    try:
        calibration.check_fits(robot)
    except CalibrationError as error:
        return None, f"joint° not shown: {path}: {error}"
    return calibration, ""


def run(args: argparse.Namespace) -> int:
    robot, port = robot_and_port(args)
    calibration, note = _calibration(robot, port, args.calibration)
    bus = Bus.open(port, args.baud or robot.bus.baudrate, protocol=robot.bus.protocol)
    healthy = True
    silent = 0
    print(_HEADER)
    try:
        for joint in robot.joints:
            servo = servo_driver(bus, joint.servo_id, joint.model)
            try:
                servo.connect()
                status = servo.status()
            except StatusReturnLevelError:
                print(
                    _problem_row(
                        joint,
                        "answers PING only (Status Return Level 0): run "
                        "`nicu-arm configure`, which sets 2",
                    )
                )
                healthy = False
                continue
            except BusTimeoutError:
                print(_problem_row(joint, f"no answer at {bus.baudrate} bps"))
                healthy = False
                silent += 1
                continue
            except (WrongModelError, BusError) as error:
                print(_problem_row(joint, f"error: {error}"))
                healthy = False
                continue
            print(_row(joint, status, calibration))
            healthy = healthy and status.error_bits == 0
    finally:
        bus.close()
    if silent == len(robot.joints):
        raise BusTimeoutError(
            f"no servo of {robot.name!r} answered at {bus.baudrate} bps on {port}: wrong "
            "baud rate or port?"
        )
    if note:
        print(f"nicu-arm status: {note}", file=sys.stderr)
    return 0 if healthy else 1
