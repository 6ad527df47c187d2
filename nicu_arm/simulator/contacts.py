"""Which contacts of a robot's body PyBullet checks: not those between links welded to the base.

Links joined to the fixed base by fixed joints only (the torso, the head of NICU) can never move
apart, so a contact between two of them would only cost time and push the solver.
"""

from __future__ import annotations

from collections.abc import Sequence

from hal.quiet_output import quiet_output
from nicu_arm.simulator.motor import JointInfo

with quiet_output():  # its build banner
    import pybullet as p

__all__ = ["ignore_welded_pairs"]


def ignore_welded_pairs(client_id: int, body_id: int, joints: Sequence[JointInfo]) -> None:
    """Skip contacts between the links of ``body_id`` (in client ``client_id``) that are welded
    to its base, the base included; ``joints`` are all the body's URDF joints."""
    parent = {
        info.index: p.getJointInfo(body_id, info.index, physicsClientId=client_id)[16]
        for info in joints
    }
    by_index = {info.index: info for info in joints}

    def welded(index: int) -> bool:
        while index != -1:
            if by_index[index].movable:
                return False
            index = parent[index]
        return True

    static = [-1, *(i for i in by_index if welded(i))]
    for a_pos, a in enumerate(static):
        for b in static[a_pos + 1 :]:
            p.setCollisionFilterPair(body_id, body_id, a, b, 0, physicsClientId=client_id)
