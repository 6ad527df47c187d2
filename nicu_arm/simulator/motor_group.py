"""The DC motors of one PyBullet world, driven together before every physics step.

Each :class:`~nicu_arm.simulator.motor.DCMotorJoint` turns its joint with the motor's torque
(``TORQUE_CONTROL``) and brakes it with its gearbox's friction budget as the force cap of a
velocity motor whose target is 0 (``VELOCITY_CONTROL``: BAM's stopping-torque clip, solved
implicitly). Both need the torque the rest of the world puts on the joint (gravity, the other
links' motion): PyBullet's inverse dynamics at zero acceleration, ``-bias``, in N*m.
"""

from __future__ import annotations

from hal.quiet_output import quiet_output
from nicu_arm.simulator.motor import DCMotorJoint

with quiet_output():  # its build banner
    import pybullet as p

__all__ = ["DCMotorGroup"]


class DCMotorGroup:
    """The DC-motor joints of the body ``body_id`` in client ``client_id``; ``movable_indices``
    are the body's movable PyBullet joints, in the order inverse dynamics takes them."""

    def __init__(self, client_id: int, body_id: int, movable_indices: list[int]) -> None:
        self._client_id = client_id
        self._body_id = body_id
        self._movable_indices = movable_indices
        self._zero_accelerations = [0.0] * len(movable_indices)
        self.joints: list[DCMotorJoint] = []
        self._slots: list[int] = []  # each motor's place among the movable joints
        self._indices: list[int] = []  # and its PyBullet joint index

    def add(self, joint: DCMotorJoint, index: int) -> None:
        """Drive ``joint``, PyBullet joint ``index`` of the body, from the next step on."""
        self.joints.append(joint)
        self._slots.append(self._movable_indices.index(index))
        self._indices.append(index)

    def drive(self, dt: float) -> None:
        """Set every motor's torque and friction budget for the next step of ``dt`` seconds."""
        cid, body = self._client_id, self._body_id
        states = p.getJointStates(body, self._movable_indices, physicsClientId=cid)
        q = [s[0] for s in states]
        dq = [s[1] for s in states]
        bias = p.calculateInverseDynamics(
            body, q, dq, self._zero_accelerations, physicsClientId=cid
        )
        driven = [
            joint.drive_step(q[slot], dq[slot], -bias[slot], dt)
            for joint, slot in zip(self.joints, self._slots, strict=True)
        ]
        indices = self._indices
        p.setJointMotorControlArray(
            body,
            indices,
            p.VELOCITY_CONTROL,
            targetVelocities=[0.0] * len(indices),
            forces=[budget for _, budget in driven],
            physicsClientId=cid,
        )
        torques = [torque for torque, _ in driven]
        p.setJointMotorControlArray(
            body, indices, p.TORQUE_CONTROL, forces=torques, physicsClientId=cid
        )
