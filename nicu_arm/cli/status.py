"""``nicu-arm status``: position, speed, load, voltage, temperature and errors of each servo."""

from __future__ import annotations

import argparse
import math

from hal.bus import Bus
from hal.errors import BusError, BusTimeoutError, StatusReturnLevelError, WrongModelError
from hal.servos import ServoStatus, servo_driver
from nicu_arm.cli.options import add_port_arguments, add_robot_argument, robot_and_port
from nicu_arm.robot_config import JointConfig

__all__ = ["register", "run"]

_HEADER = (
    f"{'joint':<15} {'ID':>3} {'model':<10} {'ticks':>5} {'deg':>7} {'rad/s':>7} {'load %':>7} "
    f"{'V':>5} {'°C':>4} {'torque':<6} errors"
)


def _row(joint: JointConfig, status: ServoStatus) -> str:
    torque = "off" if not status.torque_enabled else ("cut" if status.torque_limit == 0 else "on")
    return (
        f"{joint.name:<15} {joint.servo_id:>3} {joint.model:<10} {status.position_ticks:>5} "
        f"{math.degrees(status.position_rad):>7.1f} {status.speed_rad_s:>7.2f} "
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
            "Read each servo of the robot config. Positions are shaft ticks and shaft degrees "
            "(ticks x 360/4096), speed in rad/s and load in percent of the stall torque, both "
            "counter-clockwise positive. Exit code 1 if any servo does not answer, is another "
            "model, or reports error bits."
        ),
    )
    add_port_arguments(parser)
    add_robot_argument(parser)
    parser.add_argument(
        "--baud", type=int, default=None, help="baud rate, bps (default: the robot config's)"
    )
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    robot, port = robot_and_port(args)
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
            print(_row(joint, status))
            healthy = healthy and status.error_bits == 0
    finally:
        bus.close()
    if silent == len(robot.joints):
        raise BusTimeoutError(
            f"no servo of {robot.name!r} answered at {bus.baudrate} bps on {port}: wrong "
            "baud rate or port?"
        )
    return 0 if healthy else 1
