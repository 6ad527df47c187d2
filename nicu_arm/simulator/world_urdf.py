"""The URDF a simulated world is built from: the robot's, with the joints no servo drives welded,
the links that can never move folded into the base link and, if asked, a reality gap on the
arm's chain (:mod:`nicu_arm.simulator.reality_gap`).

Welding: a movable URDF joint that is not in the robot config (NICU's left arm, for one) has no
servo on the bus; the world would only hold it at its zero. As a ``fixed`` joint at that same
zero it is the same rigid body for the arm that moves, and PyBullet's solver has half the degrees
of freedom to integrate at every step (NICU: 6 instead of 12, about 40 % less time per step).

Folding: PyBullet still carries every welded link through each step (its kinematics, bounding
box and contact pairs). A link welded to the fixed base by fixed joints all the way, with nothing
movable below it, is part of the base: its visual and collision shapes move into the base link
(their origins composed with the fixed joints', metres and radians) and the link goes; its
inertia goes too, as the world's base is fixed. Contacts with those shapes are contacts with the
base, and the arm's motion is the same bit for bit until it touches one (NICU: 19 links to 9,
about 40 % less time per step again). Links the software names stay: the base and hand links,
and a configured camera's link and the link it hides.
A hand load (:class:`HandLoad`, the ``sim:`` option ``load=KG@M``) replaces the hand link's
inertial: a point-like mass of KG kilograms (its own inertia kept) whose centre lies M metres from
the hand's joint, along the direction the link's centre of mass lay (the pendulum bench's arm).
Armature (the DC motor's rotor inertia reflected through its gearbox, kg*m^2; ``servo=dc``):
PyBullet has no armature, so it goes onto the child link of the servo's joint as a flywheel disc
centred on the link's centre of mass: the armature about the joint's axis and half of it about
each axis across it (``I + J/2 (1 + a a^T)`` in the link's inertial frame, ``a`` the axis there;
the least a rigid body can carry, as PyBullet rejects an inertia that breaks the triangle
inequality). That is exact on the joint; a parent joint sees it too, in full along a parallel
axis and half across (see :mod:`nicu_arm.simulator.motor`).
The software's own kinematics, collision check and test sets keep reading the robot's URDF.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from hal.errors import ConfigError
from nicu_arm.kinematics import MOVABLE_JOINT_TYPES, origin_transform, rpy_of_matrix
from nicu_arm.robot_config import RobotConfig
from nicu_arm.simulator.reality_gap import RealityGap, perturb_chain

__all__ = ["HandLoad", "parse_hand_load", "write_world_urdf"]

_LOAD_FORM = (
    "expected KG@M: the mass in kg and its distance from the joint in m, both > 0 (0.567@0.105)"
)


@dataclass(frozen=True)
class HandLoad:
    """A point mass on the hand link: ``mass_kg`` at ``distance_m`` from the hand's joint."""

    mass_kg: float
    distance_m: float

    def __str__(self) -> str:
        return f"{self.mass_kg:g}@{self.distance_m:g}"


def parse_hand_load(text: str, source: str = "load") -> HandLoad:
    """``KG@M`` as a :class:`HandLoad`; :class:`ConfigError` naming the form otherwise."""
    mass_text, at, distance_text = text.partition("@")
    try:
        mass, distance = float(mass_text), float(distance_text)
    except ValueError:
        raise ConfigError(source, "load", f"{_LOAD_FORM}, got {text!r}") from None
    if not at or not (0 < mass < float("inf") and 0 < distance < float("inf")):
        raise ConfigError(source, "load", f"{_LOAD_FORM}, got {text!r}")
    return HandLoad(mass, distance)


def write_world_urdf(
    robot: RobotConfig,
    gap: RealityGap | None,
    directory: Path,
    load: HandLoad | None = None,
    armatures: Mapping[str, float] | None = None,
) -> Path:
    """Write the world's copy of ``robot``'s URDF into ``directory`` and return its path: joints
    without a servo welded at zero, links that cannot move folded into the base link, ``gap``'s
    errors on the chain base link -> hand link, ``load`` on the hand link, the ``armatures``
    (kg*m^2 by URDF joint name) on the joints' child links; mesh file names made absolute so the
    copy loads from anywhere."""
    source = robot.urdf_path
    tree = ET.parse(source)
    root = tree.getroot()
    driven = {joint.urdf_joint for joint in robot.joints}
    for joint in root.iter("joint"):
        if joint.get("type") in MOVABLE_JOINT_TYPES and joint.get("name") not in driven:
            joint.set("type", "fixed")
    _fold_static_links(root, robot.base_link, _named_links(robot), str(source))
    if gap is not None:
        perturb_chain(root, robot.base_link, robot.hand_link, gap, str(source))
    if load is not None:
        _put_load(root, robot.hand_link, load, str(source))
    for joint_name, armature in (armatures or {}).items():
        _add_armature(root, joint_name, armature, str(source))
    for mesh in root.iter("mesh"):
        name = mesh.get("filename", "")
        if name and "://" not in name and not Path(name).is_absolute():
            mesh.set("filename", str((source.parent / name).resolve()))
    directory.mkdir(parents=True, exist_ok=True)
    path = directory / f"{source.stem}-world.urdf"
    tree.write(path, encoding="utf-8", xml_declaration=True)
    return path


def _put_load(root: ET.Element, hand_link: str, load: HandLoad, source: str) -> None:
    """Make the hand link's inertial ``load``'s mass at its distance (see the module
    docstring)."""
    link = next(
        (element for element in root.iter("link") if element.get("name") == hand_link), None
    )
    inertial = None if link is None else link.find("inertial")
    origin = None if inertial is None else inertial.find("origin")
    mass = None if inertial is None else inertial.find("mass")
    centre = [float(v) for v in (origin.get("xyz", "0 0 0") if origin is not None else "").split()]
    length = math.sqrt(sum(v * v for v in centre)) if len(centre) == 3 else 0.0
    if origin is None or mass is None or length == 0.0:
        raise ConfigError(
            source, "load", f"the hand link {hand_link!r} has no centre of mass off its joint"
        )
    scale = load.distance_m / length
    origin.set("xyz", " ".join(f"{v * scale:.9g}" for v in centre))
    mass.set("value", f"{load.mass_kg:.9g}")


def _add_armature(root: ET.Element, joint_name: str, armature: float, source: str) -> None:
    """Add ``armature`` (kg*m^2) to the inertia of the joint's child link about its axis."""
    joint = next((j for j in root.iter("joint") if j.get("name") == joint_name), None)
    child = None if joint is None else joint.find("child")
    link_name = None if child is None else child.get("link")
    link = next((k for k in root.iter("link") if k.get("name") == link_name), None)
    inertial = None if link is None else link.find("inertial")
    inertia = None if inertial is None else inertial.find("inertia")
    if joint is None or inertial is None or inertia is None:
        raise ConfigError(source, joint_name, "a servo joint needs a child link with an inertia")
    axis_element = joint.find("axis")
    axis_text = "1 0 0" if axis_element is None else axis_element.get("xyz", "1 0 0")
    axis = np.array([float(v) for v in axis_text.split()])
    frame = origin_transform(inertial, source, f"{link_name}.inertial")[:3, :3]
    axis = frame.T @ (axis / np.linalg.norm(axis))  # in the inertial frame
    # a flywheel disc: J about the axis, J/2 about each axis across it (J/2 (1 + a a^T))
    added = armature / 2 * (np.eye(3) + np.outer(axis, axis))
    for (row, column), name in _INERTIA_CELLS.items():
        value = float(inertia.get(name, "0")) + added[row, column]
        inertia.set(name, f"{value:.9g}")


_INERTIA_CELLS = {
    (0, 0): "ixx",
    (0, 1): "ixy",
    (0, 2): "ixz",
    (1, 1): "iyy",
    (1, 2): "iyz",
    (2, 2): "izz",
}


def _named_links(robot: RobotConfig) -> set[str]:
    """The links the software finds by name in the world: the hand, and a camera's link and
    its parent (which the camera hides); the parent is found when folding."""
    named = {robot.hand_link}
    if robot.camera is not None:
        named.add(robot.camera.link)
    return named


def _fold_static_links(root: ET.Element, base_link: str, named: set[str], source: str) -> None:
    """Fold into ``base_link`` every link welded to it with no movable joint and no link of
    ``named`` (or their parents) in its subtree (see the module docstring); in place. ``source``
    names the URDF in errors."""
    links = {link.get("name", ""): link for link in root.findall("link")}
    joint_to: dict[str, ET.Element] = {}  # child link -> the joint it hangs from
    children: dict[str, list[str]] = {name: [] for name in links}
    for joint in root.findall("joint"):
        parent, child = joint.find("parent"), joint.find("child")
        if parent is not None and child is not None:
            joint_to[child.get("link", "")] = joint
            children.setdefault(parent.get("link", ""), []).append(child.get("link", ""))
    keep = set(named) | {_parent(joint_to[name]) for name in named if name in joint_to}

    def static_subtree(name: str) -> bool:
        if name in keep or joint_to[name].get("type") != "fixed":
            return False
        return all(static_subtree(child) for child in children.get(name, []))

    def fold(name: str, base_from_parent: np.ndarray) -> None:
        joint = joint_to[name]
        where = f"joint[{joint.get('name', '')}]"
        base_from_link = base_from_parent @ origin_transform(joint, source, where)
        link = links[name]
        for element in link:
            if element.tag in ("visual", "collision"):
                shape = origin_transform(element, source, f"link[{name}].{element.tag}")
                _set_origin(element, base_from_link @ shape)
                links[base_link].append(element)
        root.remove(link)
        root.remove(joint)
        for child in children.get(name, []):
            fold(child, base_from_link)

    for name in list(children.get(base_link, [])):
        if static_subtree(name):
            fold(name, np.eye(4))


def _parent(joint: ET.Element) -> str:
    parent = joint.find("parent")
    return "" if parent is None else parent.get("link", "")


def _set_origin(element: ET.Element, transform: np.ndarray) -> None:
    """Write ``transform`` (4, 4) as the element's ``<origin>``, at full float precision."""
    origin = element.find("origin")
    if origin is None:
        origin = ET.SubElement(element, "origin")
    origin.set("xyz", " ".join(repr(float(v)) for v in transform[:3, 3]))
    origin.set("rpy", " ".join(repr(v) for v in rpy_of_matrix(transform[:3, :3])))
