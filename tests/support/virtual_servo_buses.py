"""Buses of virtual servos for the virtual-servo tests (tests/hal/virtual/test_virtual_servo*)."""

from __future__ import annotations

from wires import BAUD, WIRES, Wire

from hal.virtual import KinematicJoint, KinematicWorld, VirtualBus, VirtualServo

RANGE, ANGLE, CHECKSUM, INSTRUCTION = 0x08, 0x02, 0x10, 0x40  # Protocol 1.0 error bits
VOLTAGE, OVERHEAT, OVERLOAD = 0x01, 0x04, 0x20


SIGNED = {1.0: ("multi_turn_offset", -100), 2.0: ("homing_offset", -100)}
"""A signed register of each protocol's model and a negative value for it."""


def bus_of(wire: Wire, *ids: int, overrides: dict[str, int] | None = None) -> VirtualBus:
    """Servos of ``wire``'s model: without joints (1.0), on kinematic joints at 3 rad (2.0)."""
    if wire.protocol == 1.0:
        return make_bus(*ids, model=wire.model, overrides=overrides)
    joints = [KinematicJoint(wire.table.physical, 3.0) for _ in ids]
    servos = [
        VirtualServo(wire.model, servo_id=i, baudrate=BAUD, joint=j, overrides=overrides)
        for i, j in zip(ids, joints, strict=True)
    ]
    return VirtualBus(servos, world=KinematicWorld(joints))


def make_bus(
    *ids: int, model: str = "MX-64", overrides: dict[str, int] | None = None
) -> VirtualBus:
    servos = [VirtualServo(model, servo_id=i, baudrate=BAUD, overrides=overrides) for i in ids]
    return VirtualBus(servos)


T2 = WIRES[2.0].table
"""The Protocol 2.0 test model's control table."""
