"""Joint calibration: ticks <-> URDF joint radians, per joint, and calibration files.

For each joint a calibration holds the tick at which the URDF joint is at zero (``zero_tick``),
the direction (+1 when the URDF angle grows with ticks) and the measured range of motion
(``min_tick``..``max_tick``), with the servo model's ticks per revolution (4096 on the MX; from
its control table). Conversions (:mod:`hal.units` turns ticks into shaft radians)::

    radians = direction * (ticks - zero_tick) * 2*pi / ticks_per_revolution
    ticks   = round(zero_tick + direction * radians * ticks_per_revolution / (2*pi))

Nothing above this module sees a tick. Calibration files are YAML, one per robot and backend,
written atomically; each carries the robot name and servo IDs it belongs to.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from hal.control_table import control_table
from hal.errors import ConfigError
from hal.units import radians_to_ticks_exact, ticks_to_radians
from hal.yaml_documents import load_mapping, parse_document
from nicu_arm.atomic import atomic_write_text
from nicu_arm.errors import CalibrationError
from nicu_arm.robot_config import RobotConfig

__all__ = [
    "Calibration",
    "JointCalibration",
    "load_calibration",
    "nominal_sim_calibration",
]


@dataclass(frozen=True)
class JointCalibration:
    """Calibration of one joint: zero tick, direction and measured range (ticks), and the
    model's ``ticks_per_revolution``."""

    name: str
    servo_id: int
    zero_tick: int
    direction: int
    min_tick: int
    max_tick: int
    ticks_per_revolution: int = 4096

    def to_radians(self, ticks: float) -> float:
        """URDF joint angle (radians) at servo position ``ticks``."""
        return self.direction * ticks_to_radians(ticks - self.zero_tick, self.ticks_per_revolution)

    def ticks_at(self, radians: float) -> float:
        """Servo position (ticks, unrounded) for URDF joint angle ``radians``."""
        shaft = self.direction * radians
        return self.zero_tick + radians_to_ticks_exact(shaft, self.ticks_per_revolution)

    def to_ticks(self, radians: float) -> int:
        """Servo position (ticks, rounded to the nearest) for URDF joint angle ``radians``."""
        return round(self.ticks_at(radians))

    @property
    def range(self) -> tuple[float, float]:
        """The measured range of motion as URDF joint angles [low, high] in radians."""
        ends = sorted((self.to_radians(self.min_tick), self.to_radians(self.max_tick)))
        return ends[0], ends[1]


@dataclass(frozen=True)
class Calibration:
    """The calibration of every servo-driven joint of one robot on one backend."""

    robot: str
    backend: str
    joints: dict[str, JointCalibration]
    created: str = ""

    def joint(self, name: str) -> JointCalibration:
        try:
            return self.joints[name]
        except KeyError:
            raise CalibrationError(
                f"the calibration of {self.robot!r} has no joint {name!r}: "
                "run `nicu-arm calibrate` again"
            ) from None

    def to_radians(self, names: list[str], ticks: np.ndarray) -> np.ndarray:
        """URDF joint angles (radians) of joints ``names`` at servo positions ``ticks``."""
        pairs = zip(names, ticks, strict=True)
        return np.array([self.joint(name).to_radians(float(t)) for name, t in pairs])

    def check_fits(self, robot: RobotConfig) -> None:
        """Raise :class:`CalibrationError` unless this calibration belongs to ``robot``."""
        if self.robot != robot.name:
            raise CalibrationError(
                f"calibration is for robot {self.robot!r}, not {robot.name!r}: "
                f"pass the right --calibration or run `nicu-arm calibrate --robot {robot.name}`"
            )
        for joint in robot.joints:
            measured = self.joints.get(joint.name)
            if measured is None or measured.servo_id != joint.servo_id:
                found = "missing" if measured is None else f"servo ID {measured.servo_id}"
                raise CalibrationError(
                    f"calibration of {robot.name!r} does not match the robot config at joint "
                    f"{joint.name!r} (config: servo ID {joint.servo_id}, calibration: {found}): "
                    f"run `nicu-arm calibrate --robot {robot.name}` again"
                )

    def to_document(self) -> dict[str, Any]:
        return {
            "robot": self.robot,
            "backend": self.backend,
            "created": self.created,
            "joints": {
                name: {key: value for key, value in dataclasses.asdict(j).items() if key != "name"}
                for name, j in self.joints.items()
            },
        }

    def save(self, path: str | Path) -> None:
        """Write the calibration to ``path`` atomically (YAML)."""
        header = "# nicu-arm joint calibration: ticks at URDF zero, direction, measured range\n"
        atomic_write_text(path, header + yaml.safe_dump(self.to_document(), sort_keys=False))

    @staticmethod
    def now() -> str:
        return datetime.now(UTC).isoformat(timespec="seconds")


def nominal_sim_calibration(robot: RobotConfig) -> Calibration:
    """The calibration the simulator's hidden mounting offsets imply: zero tick =
    ``sim_mounting_offset``, the config's direction, the whole tick range. It is what
    ``nicu-arm calibrate --backend sim`` recovers, for tests and benchmarks that need a
    calibrated simulated arm without running the procedure."""
    joints = {
        j.name: JointCalibration(
            j.name, j.servo_id, j.sim_mounting_offset, j.direction, 0, tpr - 1, tpr
        )
        for j in robot.joints
        for tpr in [control_table(j.model).physical.ticks_per_revolution]
    }
    return Calibration(robot.name, "sim", joints)


def load_calibration(path: str | Path) -> Calibration:
    """Read a calibration file; a missing file or bad field is a clear error."""
    text = str(path)
    if not Path(path).exists():
        raise CalibrationError(
            f"no calibration at {text}",
            hint="run `nicu-arm calibrate` first (or pass --calibration FILE)",
        )
    document = load_mapping(path)
    joints = document.get("joints")
    if isinstance(joints, dict):  # a joint's name is its key in the file
        for name, entry in joints.items():
            if isinstance(entry, dict):
                if "name" in entry:
                    raise ConfigError(text, f"joints.{name}.name", "the joint's name is its key")
                entry["name"] = name
    if "created" in document:  # an ISO time; YAML may read it as a datetime
        document["created"] = str(document["created"])
    calibration = parse_document(Calibration, document, text)
    for name, joint in calibration.joints.items():
        if joint.direction not in (1, -1):
            raise ConfigError(text, f"joints.{name}.direction", "expected 1 or -1")
    return calibration
