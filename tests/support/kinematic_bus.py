"""A Bus on virtual servos with kinematic joints, for driver tests on either protocol."""

from __future__ import annotations

import math

from hal.bus import Bus
from hal.control_table import control_table
from hal.virtual import KinematicJoint, KinematicWorld, VirtualBus, VirtualServo
from hal.virtual.port import VirtualPortHandler

BAUD = 1_000_000


def kinematic_bus(*specs: tuple[str, int], protocol: float = 1.0) -> tuple[Bus, VirtualBus]:
    """A bus at 1 Mbps with kinematic servos ``(model, id)``, each starting at tick 2048 (pi rad),
    Return Delay Time 0; ``protocol`` is the models' (1.0 or 2.0)."""
    joints, servos = [], []
    for model, servo_id in specs:
        joint = KinematicJoint(control_table(model).physical, math.pi)
        joints.append(joint)
        servos.append(
            VirtualServo(
                model,
                servo_id=servo_id,
                baudrate=BAUD,
                joint=joint,
                overrides={"return_delay_time": 0},
            )
        )
    virtual = VirtualBus(servos, KinematicWorld(joints))
    return Bus(VirtualPortHandler(virtual), BAUD, protocol=protocol), virtual
