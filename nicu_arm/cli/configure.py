"""``nicu-arm configure``: write the robot config's EEPROM settings to the servos, verified."""

from __future__ import annotations

import argparse
from pathlib import Path

from hal.baud import register_from_baudrate
from hal.bus import Bus
from hal.control_table import control_table
from hal.errors import NicuArmError
from nicu_arm.calibrate import write_firmware_limits
from nicu_arm.calibration import load_calibration
from nicu_arm.cli.port_option import add_port_argument, add_robot_argument, open_bus
from nicu_arm.paths import calibration_path
from nicu_arm.robot_config import JointConfig, RobotConfig, load_robot

__all__ = ["ConfigureError", "configure_servo", "register", "run"]


class ConfigureError(NicuArmError):
    """A servo cannot be configured now (torque on, EEPROM locked, or it kept another value)."""


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = subparsers.add_parser(
        "configure",
        help="write the robot config's EEPROM settings to the servos, with read-back",
        description=(
            "For every servo of the robot config: check that torque is off and the EEPROM is "
            "not locked, then write Return Delay Time, Max Torque, Temperature and Voltage "
            "Limits, Alarm LED and Shutdown masks from the config (register units), read them "
            "back, and, when a calibration exists, the CW/CCW Angle Limits. --assign-id and "
            "--from-baud set a new servo's ID and baud rate first."
        ),
    )
    add_port_argument(parser)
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
        help="calibration for the Angle Limits (default: the serial calibration, if any)",
    )
    parser.set_defaults(run=run)


def _check_writable(bus: Bus, joint: JointConfig) -> None:
    table = control_table(joint.model)
    state = bus.read_registers(joint.servo_id, table, ["torque_enable", "lock"])
    if state["torque_enable"]:
        raise ConfigureError(
            f"servo {joint.servo_id} ({joint.name}) has torque on; EEPROM settings are written "
            "with torque off so the arm cannot move unexpectedly: turn torque off "
            "(support the arm first) and run configure again"
        )
    if state["lock"]:
        raise ConfigureError(
            f"servo {joint.servo_id} ({joint.name}) has its EEPROM locked (Lock = 1) until it "
            "is powered off: power-cycle the servo and run configure again"
        )


def configure_servo(bus: Bus, joint: JointConfig, settings: dict[str, int]) -> None:
    """Write ``settings`` (register name → value) to one servo's EEPROM and verify them."""
    _check_writable(bus, joint)
    table = control_table(joint.model)
    for name, value in settings.items():
        bus.write(joint.servo_id, table, name, value)
    kept = {name: bus.read(joint.servo_id, table, name) for name in settings}
    if kept != settings:
        raise ConfigureError(
            f"servo {joint.servo_id} ({joint.name}) kept {kept} after writing {settings}"
        )


def _eeprom_settings(robot: RobotConfig) -> dict[str, int]:
    return {"return_delay_time": robot.bus.return_delay_time, **robot.eeprom}


def _assign_id(bus: Bus, robot: RobotConfig, old_id: int, joint_name: str) -> None:
    joint = robot.joint(joint_name)
    table = control_table(joint.model)
    found = bus.ping(old_id)
    if found is None:
        raise ConfigureError(f"no servo answers at ID {old_id}: run `nicu-arm scan` to find it")
    if bus.ping(joint.servo_id) is not None and joint.servo_id != old_id:
        raise ConfigureError(
            f"ID {joint.servo_id} is already taken on this bus: connect the new servo alone"
        )
    _check_writable(bus, JointConfig(**{**joint.__dict__, "servo_id": old_id}))
    bus.write(old_id, table, "id", joint.servo_id)
    print(f"servo at ID {old_id} is now ID {joint.servo_id} ({joint.name})")


def run(args: argparse.Namespace) -> int:
    robot = load_robot(args.robot)
    if args.from_baud:
        with open_bus(args.port, args.from_baud) as bus:
            value = register_from_baudrate(robot.bus.baudrate)
            for joint in robot.joints:
                _check_writable(bus, joint)
                bus.write(joint.servo_id, control_table(joint.model), "baud_rate", value)
            print(f"switched {len(robot.joints)} servos to {robot.bus.baudrate} bps")
    with open_bus(args.port, robot.bus.baudrate) as bus:
        if args.assign_id:
            _assign_id(bus, robot, int(args.assign_id[0]), args.assign_id[1])
        settings = _eeprom_settings(robot)
        for joint in robot.joints:
            configure_servo(bus, joint, settings)
            print(f"{joint.name:<15} ID {joint.servo_id:>3}: {settings} verified")
        path = args.calibration or calibration_path(robot.name, "serial")
        if Path(path).is_file():
            write_firmware_limits(robot, bus, load_calibration(path))
            print(f"wrote CW/CCW Angle Limits from {path}")
        else:
            print(
                f"no calibration at {path}: Angle Limits left as they are "
                "(run `nicu-arm calibrate`, which writes them)"
            )
    return 0
