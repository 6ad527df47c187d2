"""Safety: what may be commanded, and what the arm must do when readings go wrong.

Joint angles here are URDF joint angles in radians, in the order of the robot config's joints.

* Limits per joint are the robot config's ``limits_deg`` intersected with the calibrated range.
* A target outside the limits is **rejected** (:meth:`SafetyPolicy.check_limits`) for a user's
  command, or **saturated with a flag** (:meth:`SafetyPolicy.saturate`) for the learner's
  exploration, which must know that it hit a limit.
* A move is cut into waypoints no joint of which changes by more than ``max_step`` from the one
  before (present ± max relative move), and every waypoint is checked for collisions.
* The watchdog compares load (percent of the torque limit), temperature (°C) and voltage (V) with
  the robot config's safety limits at every reading while the servos move, and refuses a move
  whose joint stalls short of its goal (:meth:`Watchdog.check_progress`).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from nicu_arm.calibration import Calibration
from nicu_arm.collision import CollisionChecker
from nicu_arm.errors import (
    CollisionError,
    LoadLimitError,
    SafetyLimitError,
    StalledMoveError,
    TemperatureLimitError,
    VoltageLimitError,
)
from nicu_arm.robot_config import RobotConfig

__all__ = [
    "SafetyPolicy",
    "ServoReading",
    "Watchdog",
]


_log = logging.getLogger(__name__)

REST_TOLERANCE_RAD = math.radians(0.3)
"""A joint whose angle stays within this of where it came to rest (radians; about 3.5 ticks of a
4096-tick servo, above a pressed shaft's jitter) is at rest."""


class ServoReading(NamedTuple):
    """What the watchdog looks at for one servo: load in percent of the torque limit (signed),
    temperature in °C, supply voltage in volts."""

    load_percent: float
    temperature_c: float
    voltage_v: float


class SafetyPolicy:
    """Limits, step clamp, collision check and watchdog of one robot with one calibration."""

    def __init__(
        self,
        robot: RobotConfig,
        calibration: Calibration,
        collisions: CollisionChecker | None = None,
    ) -> None:
        self.robot = robot
        self.joint_names = [j.name for j in robot.joints]
        self._urdf_names = [j.urdf_joint for j in robot.joints]
        lows, highs = [], []
        for joint in robot.joints:
            measured_low, measured_high = calibration.joint(joint.name).range
            low, high = max(joint.limits[0], measured_low), min(joint.limits[1], measured_high)
            if low >= high:
                raise SafetyLimitError(
                    f"{joint.name}: the calibrated range [{math.degrees(measured_low):.1f}, "
                    f"{math.degrees(measured_high):.1f}] deg does not overlap the config's limits "
                    f"[{math.degrees(joint.limits[0]):.1f}, {math.degrees(joint.limits[1]):.1f}] "
                    "deg: run `nicu-arm calibrate` again"
                )
            lows.append(low)
            highs.append(high)
        self.limits = np.column_stack([lows, highs])
        self.max_step = robot.safety.max_step
        self._collisions = collisions

    def check_limits(self, target: np.ndarray) -> None:
        """Raise :class:`SafetyLimitError` naming each joint of ``target`` outside its limits."""
        problems = []
        for name, angle, (low, high) in zip(self.joint_names, target, self.limits, strict=True):
            if not math.isfinite(angle):
                problems.append(f"{name} is {angle}")
            elif not low <= angle <= high:
                problems.append(
                    f"{name} {math.degrees(angle):.1f} deg outside "
                    f"[{math.degrees(low):.1f}, {math.degrees(high):.1f}]"
                )
        if problems:
            raise SafetyLimitError("target rejected: " + "; ".join(problems))

    def saturate(self, target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``target`` clipped into the limits, and a boolean mask of the joints that were clipped.

        For the learner's exploration only; a user's command goes through :meth:`check_limits`.
        """
        if not np.isfinite(target).all():
            raise SafetyLimitError(f"target has non-finite joint angles: {target}")
        clipped = target.clip(self.limits[:, 0], self.limits[:, 1])
        return clipped, clipped != target

    def clip(self, joints: np.ndarray) -> np.ndarray:
        """``joints`` moved into the limits (the nearest point inside them)."""
        return joints.clip(self.limits[:, 0], self.limits[:, 1])

    def waypoints(self, present: np.ndarray, target: np.ndarray) -> list[np.ndarray]:
        """Configurations from ``present`` (excluded) to ``target`` (included, inside the
        limits), no joint changing by more than ``max_step`` radians from the one before.

        Every waypoint lies inside the limits, so no goal outside them is ever sent. A joint
        that starts outside its limits (a limp arm hanging at rest, say) therefore enters them
        at the nearest limit first; that entry is the one step the clamp cannot bound.
        """
        start = self.clip(present)
        inside = bool((start == present).all())
        if not inside:
            _log.info(
                "joints start outside their limits (%s): the move enters them at the limit",
                ", ".join(
                    f"{n} {math.degrees(a):.1f} deg"
                    for n, a, b in zip(self.joint_names, present, start, strict=True)
                    if a != b
                ),
            )
        entry = [] if inside else [start]
        largest = float(np.abs(target - start).max()) if len(target) else 0.0
        count = max(1, math.ceil(largest / self.max_step - 1e-12))
        return entry + [start + (target - start) * (k / count) for k in range(1, count + 1)]

    def check_collisions(self, configurations: Sequence[np.ndarray]) -> None:
        """Raise :class:`CollisionError` if any configuration makes links collide."""
        if self._collisions is None:
            return
        for configuration in configurations:
            angles = dict(zip(self._urdf_names, configuration.tolist(), strict=True))
            found = self._collisions.collisions(angles)
            if found:
                pairs = ", ".join(f"{c.link_a}/{c.link_b}" for c in found)
                degrees = ", ".join(
                    f"{n} {math.degrees(a):.1f}"
                    for n, a in zip(self.joint_names, configuration, strict=True)
                )
                raise CollisionError(f"move rejected: collision {pairs} at ({degrees}) deg")

    def watchdog(self) -> Watchdog:
        """A fresh watchdog for one move."""
        return Watchdog(self.robot)


class Watchdog:
    """Watches the readings of one move.

    Temperature and voltage trip at once. Load trips only when it stays above
    ``max_load_percent`` in one direction for ``load_trip_time`` seconds: a fast move saturates
    the motor torque while it accelerates, a joint that rings about its goal saturates it one way
    and then the other, a blocked joint pushes one way until something gives. So a reading that
    pushes the other way starts the count again, however far apart the readings are.
    """

    def __init__(self, robot: RobotConfig) -> None:
        self._robot = robot
        self._over_since: dict[int, tuple[float, bool]] = {}  # (elapsed s, pushing positive)
        self._rest: dict[int, tuple[float, float]] = {}  # joint -> (angle rad, elapsed s) at rest

    def check_progress(
        self, joints: np.ndarray, goal: np.ndarray, moving: np.ndarray, elapsed: float
    ) -> None:
        """Raise :class:`StalledMoveError` for the first joint whose servo reports Moving
        (``moving``) while its angle (``joints``, radians) has stayed within
        :data:`REST_TOLERANCE_RAD` of where it came to rest, more than that short of its
        ``goal`` (radians), for ``stall_time`` seconds of the move (``elapsed``): it makes no
        progress, and would not until the move's timeout. Call it with every reading of one
        waypoint."""
        stall_time = self._robot.safety.stall_time
        for index, (joint, angle, target, still_moving) in enumerate(
            zip(self._robot.joints, joints, goal, moving, strict=True)
        ):
            rest = self._rest.get(index)
            settling = abs(target - angle) <= REST_TOLERANCE_RAD  # at rest there: not stalled
            if (
                not still_moving
                or settling
                or rest is None
                or abs(angle - rest[0]) > REST_TOLERANCE_RAD
            ):
                self._rest[index] = (float(angle), elapsed)
            elif elapsed - rest[1] >= stall_time:
                raise StalledMoveError(
                    joint.name, joint.servo_id, float(target - angle), elapsed - rest[1]
                )

    def check(self, readings: Sequence[ServoReading], elapsed: float) -> None:
        """Raise the matching :class:`WatchdogError` for ``readings`` taken ``elapsed`` seconds
        into the move."""
        limits = self._robot.safety
        for index, (joint, reading) in enumerate(zip(self._robot.joints, readings, strict=True)):
            if abs(reading.load_percent) > limits.max_load_percent:
                positive = reading.load_percent > 0
                since, side = self._over_since.setdefault(index, (elapsed, positive))
                if side != positive:
                    since = elapsed
                    self._over_since[index] = (since, positive)
                if elapsed - since >= limits.load_trip_time:
                    raise LoadLimitError(
                        joint.name,
                        joint.servo_id,
                        abs(reading.load_percent),
                        limits.max_load_percent,
                        f"for {elapsed - since:.2f} s; torque is off: remove the obstruction, "
                        "then turn torque on again",
                    )
            else:
                self._over_since.pop(index, None)
            if reading.temperature_c > limits.max_temperature_c:
                raise TemperatureLimitError(
                    joint.name,
                    joint.servo_id,
                    reading.temperature_c,
                    limits.max_temperature_c,
                    "torque is off: let the servo cool down before moving again",
                )
            if not limits.min_voltage_v <= reading.voltage_v <= limits.max_voltage_v:
                limit = (
                    limits.min_voltage_v
                    if reading.voltage_v < limits.min_voltage_v
                    else limits.max_voltage_v
                )
                raise VoltageLimitError(
                    joint.name,
                    joint.servo_id,
                    reading.voltage_v,
                    limit,
                    "the arm holds its position: check the power supply",
                )
