"""``nicu-arm configure``: write the robot config's EEPROM settings to the servos, verified."""

from __future__ import annotations

import argparse
from pathlib import Path

from hal.bus import Bus
from nicu_arm.calibration import load_calibration
from nicu_arm.calibration_procedure import write_firmware_limits
from nicu_arm.cli.options import add_port_arguments, add_robot_argument, robot_and_port
from nicu_arm.configure import (
    assign_id,
    configure_servo,
    eeprom_settings,
    motion_settings,
    switch_baudrate,
)
from nicu_arm.paths import calibration_path
from nicu_arm.simulator import is_sim_port

__all__ = ["register", "run"]


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = subparsers.add_parser(
        "configure",
        help="write the robot config's EEPROM settings to the servos, with read-back",
        description=(
            "For every servo of the robot config: check that torque is off and the EEPROM is "
            "not locked, then write Status Return Level 2, Return Delay Time and the config's "
            "eeprom settings (register units: Max Torque or PWM Limit, Temperature and Voltage "
            "Limits, Shutdown mask, ...), read them back, and, when a calibration exists, the "
            "goal limits (CW/CCW Angle Limit on Protocol 1.0, Min/Max Position Limit on 2.0). "
            "On Protocol 2.0 also Operating Mode 3 (position), Homing Offset 0, and Profile "
            "Velocity and Acceleration (RAM, until power-off). --assign-id and --from-baud set a "
            "new servo's ID and baud rate first."
        ),
    )
    add_port_arguments(parser)
    add_robot_argument(parser)
    parser.add_argument(
        "--assign-id",
        nargs=2,
        metavar=("OLD_ID", "JOINT"),
        help="first give the servo now at OLD_ID the config's ID of JOINT (connect it alone)",
    )
    parser.add_argument(
        "--from-baud",
        type=int,
        metavar="BPS",
        help="the servos answer at this baud rate now; switch them to the config's first",
    )
    parser.add_argument(
        "--calibration",
        type=Path,
        help="calibration for the goal limits (default: the backend's calibration, if any)",
    )
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    robot, port = robot_and_port(args)
    if args.from_baud:
        with Bus.open(port, args.from_baud, protocol=robot.bus.protocol) as bus:
            switch_baudrate(bus, robot)
            print(f"switched {len(robot.joints)} servos to {robot.bus.baudrate} bps")
    with Bus.open(port, robot.bus.baudrate, protocol=robot.bus.protocol) as bus:
        if args.assign_id:
            old_id = int(args.assign_id[0])
            joint = assign_id(bus, robot, old_id, args.assign_id[1])
            print(f"servo at ID {old_id} is now ID {joint.servo_id} ({joint.name})")
        backend = "sim" if is_sim_port(port) else "serial"
        speed = robot.safety.moving_speed if backend == "sim" else robot.safety.serial_moving_speed
        settings = {**eeprom_settings(robot), **motion_settings(robot, speed)}
        for joint in robot.joints:
            configure_servo(bus, joint, settings)
            print(f"{joint.name:<15} ID {joint.servo_id:>3}: {settings} verified")
        path = args.calibration or calibration_path(robot.name, backend)
        if Path(path).is_file():
            write_firmware_limits(robot, bus, load_calibration(path))
            print(f"wrote the goal limits (Angle / Position Limits) from {path}")
        else:
            print(
                f"no calibration at {path}: goal limits left as they are "
                "(run `nicu-arm calibrate`, which writes them)"
            )
    return 0
