"""The URDF a simulated world is built from: the robot's, with the joints no servo drives welded
and, if asked, a reality gap on the arm's chain (:mod:`nicu_arm.reality_gap`).

Welding: a movable URDF joint that is not in the robot config (NICU's left arm, for one) has no
servo on the bus; the world would only hold it at its zero. As a ``fixed`` joint at that same
zero it is the same rigid body for the arm that moves, and PyBullet's solver has half the degrees
of freedom to integrate at every step (NICU: 6 instead of 12, about 40 % less time per step).
The software's own kinematics, collision check and test sets keep reading the robot's URDF.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

from nicu_arm.kinematics import MOVABLE_JOINT_TYPES
from nicu_arm.reality_gap import RealityGap, perturb_chain
from nicu_arm.robot_config import RobotConfig

__all__ = ["write_world_urdf"]


def write_world_urdf(robot: RobotConfig, gap: RealityGap | None, directory: Path) -> Path:
    """Write the world's copy of ``robot``'s URDF into ``directory`` and return its path: joints
    without a servo welded at zero, ``gap``'s errors on the chain base link -> hand link; mesh
    file names made absolute so the copy loads from anywhere."""
    source = robot.urdf_path
    tree = ET.parse(source)
    root = tree.getroot()
    driven = {joint.urdf_joint for joint in robot.joints}
    for joint in root.iter("joint"):
        if joint.get("type") in MOVABLE_JOINT_TYPES and joint.get("name") not in driven:
            joint.set("type", "fixed")
    if gap is not None:
        perturb_chain(root, robot.base_link, robot.hand_link, gap, str(source))
    for mesh in root.iter("mesh"):
        name = mesh.get("filename", "")
        if name and "://" not in name and not Path(name).is_absolute():
            mesh.set("filename", str((source.parent / name).resolve()))
    directory.mkdir(parents=True, exist_ok=True)
    path = directory / f"{source.stem}-world.urdf"
    tree.write(path, encoding="utf-8", xml_declaration=True)
    return path
