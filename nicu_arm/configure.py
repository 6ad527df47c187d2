"""Writing a robot config's EEPROM settings to its servos, verified by read-back.

EEPROM registers are written with torque off (so the arm cannot move unexpectedly; Protocol 2.0
servos refuse EEPROM writes with torque on anyway) and, on Protocol 1.0, the EEPROM unlocked
(Lock = 1 holds until a power cycle). Values are register units. A servo at Status Return Level 0
(PING only) or 1 (no reply to writes) is first set to 2, so that every write can be verified.
On 2.0 the robot config's ``eeprom`` sets Operating Mode 3 (position), which the arm needs;
Homing Offset is left at 0 (calibration maps the ticks).
"""

from __future__ import annotations

from dataclasses import replace

from hal.baud import register_from_baudrate
from hal.bus import Bus
from hal.control_table import control_table
from hal.errors import StatusReturnLevelError
from hal.register_roles import POSITION_MODE
from nicu_arm.errors import ConfigureError
from nicu_arm.robot_config import JointConfig, RobotConfig

__all__ = [
    "answer_every_instruction",
    "assign_id",
    "check_writable",
    "configure_servo",
    "eeprom_settings",
    "motion_settings",
    "switch_baudrate",
]


def check_writable(bus: Bus, joint: JointConfig) -> None:
    """Raise :class:`ConfigureError` unless the joint's servo has torque off and EEPROM unlocked."""
    table = control_table(joint.model)
    names = ["torque_enable", "lock"] if "lock" in table else ["torque_enable"]
    state = bus.read_registers(joint.servo_id, table, names)
    if state["torque_enable"]:
        raise ConfigureError(
            f"servo {joint.servo_id} ({joint.name}) has torque on; EEPROM settings are written "
            "with torque off so the arm cannot move unexpectedly: turn torque off "
            "(support the arm first) and run configure again"
        )
    if state.get("lock"):
        raise ConfigureError(
            f"servo {joint.servo_id} ({joint.name}) has its EEPROM locked (Lock = 1) until it "
            "is powered off: power-cycle the servo and run configure again"
        )


def eeprom_settings(robot: RobotConfig) -> dict[str, int]:
    """Register name → value that ``configure`` writes to every servo of ``robot``: Status
    Return Level 2, Return Delay Time, the config's ``eeprom``; on Protocol 2.0 also Operating
    Mode 3 (position) and Homing Offset 0 (the calibration maps ticks to angles)."""
    settings = {"status_return_level": 2, "return_delay_time": robot.bus.return_delay_time}
    if robot.bus.protocol == 2.0:
        settings.update(operating_mode=POSITION_MODE, homing_offset=0)
    return {**settings, **robot.eeprom}


def motion_settings(robot: RobotConfig, moving_speed: int) -> dict[str, int]:
    """The RAM motion settings ``configure`` writes on Protocol 2.0 (none on 1.0): Profile
    Velocity ``moving_speed`` (0.229 rpm) and the config's Profile Acceleration (214.577
    rev/min²). They hold until the servo loses power; the arm writes them again when it
    connects."""
    if robot.bus.protocol != 2.0:
        return {}
    return {
        "profile_velocity": moving_speed,
        "profile_acceleration": robot.safety.profile_acceleration,
    }


def answer_every_instruction(bus: Bus, joint: JointConfig) -> int:
    """Set the joint's servo to Status Return Level 2 if it is below; the level it had."""
    table = control_table(joint.model)
    try:
        bus.ping(joint.servo_id)
    except StatusReturnLevelError:
        level = 0
    else:
        level = bus.read(joint.servo_id, table, "status_return_level")
    bus.expect_status_return_level(joint.servo_id, level)
    if level < 2:
        bus.write(joint.servo_id, table, "status_return_level", 2)
    return level


def configure_servo(bus: Bus, joint: JointConfig, settings: dict[str, int]) -> None:
    """Write ``settings`` (register name → value) to one servo's EEPROM and verify them."""
    answer_every_instruction(bus, joint)
    check_writable(bus, joint)
    table = control_table(joint.model)
    for name, value in settings.items():
        bus.write(joint.servo_id, table, name, value)
    kept = {name: bus.read(joint.servo_id, table, name) for name in settings}
    if kept != settings:
        raise ConfigureError(
            f"servo {joint.servo_id} ({joint.name}) kept {kept} after writing {settings}"
        )


def switch_baudrate(bus: Bus, robot: RobotConfig) -> None:
    """Set every servo, answering at ``bus``'s baud rate now, to the robot config's baud rate
    (bps); they answer at the new rate from the next packet on."""
    value = register_from_baudrate(robot.bus.baudrate, robot.bus.protocol)
    for joint in robot.joints:
        check_writable(bus, joint)
        bus.write(joint.servo_id, control_table(joint.model), "baud_rate", value)


def assign_id(bus: Bus, robot: RobotConfig, old_id: int, joint_name: str) -> JointConfig:
    """Give the servo at ``old_id`` (connected alone) the ID of ``joint_name``; that joint."""
    joint = robot.joint(joint_name)
    if bus.ping(old_id) is None:
        raise ConfigureError(
            f"no servo answers at ID {old_id}", hint="find it with `nicu-arm scan`"
        )
    if bus.ping(joint.servo_id) is not None and joint.servo_id != old_id:
        raise ConfigureError(
            f"ID {joint.servo_id} is already taken on this bus: connect the new servo alone"
        )
    check_writable(bus, replace(joint, servo_id=old_id))
    bus.write(old_id, control_table(joint.model), "id", joint.servo_id)
    return joint
