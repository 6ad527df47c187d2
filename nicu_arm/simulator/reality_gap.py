"""A simulated world that is not the URDF: seeded link-length and joint-zero errors, backlash.

The software (kinematics, collision check, test sets, calibration's zero pose) keeps the nominal
URDF, as it would on a real arm; only the simulated world is built from a perturbed copy, so the
difference between what the model says and what the arm does can be measured.

Grammar (``--reality-gap SPEC``, or ``gap=SPEC`` in a ``sim:`` port), comma-separated:

- ``links=M``: every link of the arm (each joint origin on the chain from the base link to the
  hand link) longer or shorter by a uniform draw in [-M, M] metres;
- ``offsets=D``: every revolute joint of the chain turned at its zero by a uniform draw in
  [-D, D] degrees about its axis: the joint reads zero where the URDF's link would be D degrees
  away, which no calibration against the zero pose can see;
- ``backlash=D``: D degrees of play between every servo's output and its link
  (:class:`~nicu_arm.simulator.motor.PyBulletJoint`): the link rests up to D/2 degrees off
  what the servo reads, on the side its load pushes it to, and changes side when the load turns;
- ``seed=N``: the draws' seed (default 0); the same spec always gives the same world.

For example ``links=0.01,offsets=2,backlash=0.3,seed=1``.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np

from hal.errors import ConfigError
from nicu_arm.kinematics import axis_rotations, rpy_matrix, rpy_of_matrix

__all__ = ["RealityGap", "parse_reality_gap", "perturb_chain"]


@dataclass(frozen=True)
class RealityGap:
    """Bounds of the world's errors: ``links_m`` metres, ``offsets_deg`` degrees; ``seed``;
    ``backlash_deg`` degrees of play at every servo joint."""

    links_m: float = 0.0
    offsets_deg: float = 0.0
    seed: int = 0
    backlash_deg: float = 0.0

    def spec(self) -> str:
        """The spec string of this gap (parses back to it)."""
        backlash = f"backlash={self.backlash_deg:g}," if self.backlash_deg else ""
        return f"links={self.links_m:g},offsets={self.offsets_deg:g},{backlash}seed={self.seed}"


def parse_reality_gap(text: str) -> RealityGap:
    """Parse ``links=M,offsets=D,backlash=D,seed=N`` (any subset); :class:`ConfigError` naming
    the item."""
    values: dict[str, float] = {}
    for item in filter(None, (part.strip() for part in text.split(","))):
        key, equals, value = item.partition("=")
        if not equals or key not in ("links", "offsets", "backlash", "seed"):
            raise ConfigError(
                text, item, "expected links=METRES, offsets=DEGREES, backlash=DEGREES or seed=N"
            )
        try:
            number = float(value)
        except ValueError:
            raise ConfigError(text, key, f"expected a number, got {value!r}") from None
        if not math.isfinite(number) or number < 0:
            raise ConfigError(text, key, f"expected a number >= 0, got {value!r}")
        if key == "seed" and not number.is_integer():
            raise ConfigError(text, key, f"expected an integer, got {value!r}")
        values[key] = number
    return RealityGap(
        values.get("links", 0.0),
        values.get("offsets", 0.0),
        int(values.get("seed", 0)),
        values.get("backlash", 0.0),
    )


def _chain(root: ET.Element, base_link: str, hand_link: str, path: str) -> list[ET.Element]:
    """The joint elements from ``base_link`` to ``hand_link``, base first."""
    by_child: dict[str, tuple[str, ET.Element]] = {}
    for joint in root.iter("joint"):
        parent, child = joint.find("parent"), joint.find("child")
        if parent is not None and child is not None:
            by_child[child.get("link", "")] = (parent.get("link", ""), joint)
    chain: list[ET.Element] = []
    link = hand_link
    while link != base_link:
        if link not in by_child:
            raise ConfigError(path, "(chain)", f"no joint chain from {base_link} to {hand_link}")
        link, joint = by_child[link]
        chain.append(joint)
    return chain[::-1]


def _numbers(text: str | None) -> np.ndarray:
    return np.array([float(v) for v in (text or "0 0 0").split()])


def perturb_chain(
    root: ET.Element, base_link: str, hand_link: str, gap: RealityGap, source: str
) -> None:
    """Put ``gap``'s errors on the joints of the chain ``base_link -> hand_link`` of the URDF
    element tree ``root`` (in place); ``source`` names the file in errors."""
    rng = np.random.default_rng(gap.seed)
    for joint in _chain(root, base_link, hand_link, source):
        origin = joint.find("origin")
        if origin is None:
            origin = ET.SubElement(joint, "origin")
        xyz = _numbers(origin.get("xyz"))
        length = float(np.linalg.norm(xyz))
        change = rng.uniform(-gap.links_m, gap.links_m)
        if length > 0:
            xyz = xyz * max(length + change, 0.0) / length
        if joint.get("type") == "revolute":
            axis_element = joint.find("axis")
            axis = _numbers("1 0 0" if axis_element is None else axis_element.get("xyz"))
            turn = math.radians(rng.uniform(-gap.offsets_deg, gap.offsets_deg))
            about = axis_rotations(axis / np.linalg.norm(axis), np.array([turn]))[0]
            rotation = rpy_matrix(*_numbers(origin.get("rpy"))) @ about
            origin.set("rpy", " ".join(f"{v:.9g}" for v in rpy_of_matrix(rotation)))
        origin.set("xyz", " ".join(f"{v:.9g}" for v in xyz))
