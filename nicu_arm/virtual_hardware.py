"""Virtual hardware for a robot config: one virtual servo per joint on an in-process bus.

:func:`build_kinematic_bus` gives every joint a :class:`~hal.virtual.KinematicJoint` (speed-limited,
no dynamics) that starts at the joint's ``sim_mounting_offset`` tick, i.e. at URDF zero. The
servos take the config's IDs, models, bus baud rate and Return Delay Time, so the same client code
that finds the real arm finds this one.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

from hal.control_table import control_table
from hal.errors import NicuArmError
from hal.servos import ticks_to_radians
from hal.virtual import KinematicJoint, KinematicWorld, VirtualBus, VirtualServo
from nicu_arm.robot_config import RobotConfig

__all__ = ["build_kinematic_bus", "build_virtual_bus"]


def build_kinematic_bus(robot: RobotConfig) -> VirtualBus:
    """A virtual bus with ``robot``'s servos on kinematic joints, each at URDF zero."""
    joints: list[KinematicJoint] = []
    servos: list[VirtualServo] = []
    for config in robot.joints:
        physics = control_table(config.model).physical
        joint = KinematicJoint(physics, ticks_to_radians(config.sim_mounting_offset))
        joints.append(joint)
        servos.append(
            VirtualServo(
                model=config.model,
                servo_id=config.servo_id,
                baudrate=robot.bus.baudrate,
                joint=joint,
                overrides={"return_delay_time": robot.bus.return_delay_time},
            )
        )
    return VirtualBus(servos, world=KinematicWorld(joints))


@contextmanager
def build_virtual_bus(
    robot: RobotConfig, physics: str = "kinematic", gui: bool = False
) -> Iterator[VirtualBus]:
    """The virtual bus of ``robot`` with ``physics`` moving its joints, for a ``with`` block.

    Only ``"kinematic"`` exists so far; ``"pybullet"`` (and ``gui``) wait for the PyBullet world.
    """
    if physics != "kinematic" or gui:
        raise NicuArmError(
            f"physics {physics!r}{' with a GUI' if gui else ''} is not available yet; "
            "use --physics kinematic"
        )
    yield build_kinematic_bus(robot)
