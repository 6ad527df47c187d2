"""How far a simulated joint may rest from its commanded angle, as its motor predicts."""

from __future__ import annotations

import math

from nicu_arm.simulator.motor import DCMotorJoint, PyBulletJoint

TICK = 2 * math.pi / 4096
"""One tick of a 4096-tick servo, rad: what the goal is rounded to."""


def commanded_tolerance(joint: PyBulletJoint, ticks: float = 1.0) -> float:
    """The largest distance (rad) between ``joint``'s angle at rest and its goal: ``ticks``
    ticks on the ideal motor (it closes the error); on the DC motor the wider edge of its
    resting band under the load it feels now (the position loop's sag widened by the gearbox
    friction, :meth:`~nicu_arm.simulator.motor.DCMotorJoint.resting_errors`) plus those ticks."""
    if not isinstance(joint, DCMotorJoint):
        return ticks * TICK
    low, high = joint.resting_errors()
    return max(-low, high) + ticks * TICK


def resting_load_percent(joint: DCMotorJoint) -> tuple[float, float]:
    """The range of Present Load (% of the stall torque, signed like the motor torque) a DC joint
    can rest at under the load it feels now: the position loop's torque at each edge of its
    resting band."""
    servo, drive = joint.servo, joint.drive
    gain = servo.law.error_gain * drive.p_gain * servo.supply_voltage_v
    low, high = (
        100 * servo.motor.torque(gain * error, 0.0) / joint.physics.stall_torque_nm
        for error in joint.resting_errors()
    )
    return low, high
