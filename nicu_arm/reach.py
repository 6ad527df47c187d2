"""Reaching with a trained model: goal (metres, robot base frame) → joints → safety → move.

Open loop: the network maps the goal to joint angles, the safety layer checks them (limits are
**rejected**, never clamped, and the path is collision-checked), the arm moves, and the hand is
measured. Closed loop (the default) then corrects with the observed error: the goal fed to the
network is shifted by the remaining error, damped, ``g_{k+1} = g_k + gain * (goal - reached_k)``,
until the error is within the tolerance, stops improving, or ``max_moves`` is used up.

Before anything moves a goal is checked: it must be finite, and lie within ``workspace_margin``
of a hand position reached while learning (the model file keeps them). With ``nearest`` an
unreachable goal is replaced by the nearest explored position, and the result says so.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from nicu_arm.arm import Arm
from nicu_arm.errors import ModelMismatchError, UnreachableGoalError
from nicu_arm.learning.model import TrainedModel
from nicu_arm.robot_config import RobotConfig

__all__ = ["WORKSPACE_MARGIN_M", "ReachResult", "Reacher", "check_model"]

WORKSPACE_MARGIN_M = 0.02
"""How far (metres) a goal may lie from every explored hand position before it is refused."""


@dataclass
class ReachResult:
    """Outcome of one reach. Positions in metres (base frame), joints in radians (learned
    joints, model order), ``error_mm`` = |target − reached| in millimetres (``None`` for a dry
    run). ``requested`` is the user's goal when ``nearest`` replaced it."""

    target: np.ndarray
    reached: np.ndarray | None
    joints: np.ndarray
    moves: int
    tolerance_mm: float
    requested: np.ndarray | None = None
    errors_mm: list[float] = field(default_factory=list)

    @property
    def error_mm(self) -> float | None:
        return self.errors_mm[-1] if self.errors_mm else None

    @property
    def within_tolerance(self) -> bool:
        return self.error_mm is not None and self.error_mm <= self.tolerance_mm

    def to_json(self, joint_names: list[str]) -> dict[str, Any]:
        """The fields scripts rely on: ``target``, ``reached``, ``error_mm``, ``joints_deg``,
        ``moves``, plus ``within_tolerance``, ``errors_mm`` per move and ``requested``."""
        return {
            "target": [round(float(v), 6) for v in self.target],
            "reached": None if self.reached is None else [round(float(v), 6) for v in self.reached],
            "error_mm": None if self.error_mm is None else round(self.error_mm, 3),
            "joints_deg": {
                name: round(math.degrees(float(angle)), 3)
                for name, angle in zip(joint_names, self.joints, strict=True)
            },
            "moves": self.moves,
            "within_tolerance": self.within_tolerance,
            "errors_mm": [round(e, 3) for e in self.errors_mm],
            "requested": None if self.requested is None else [float(v) for v in self.requested],
        }


def check_model(
    model: TrainedModel, robot: RobotConfig, limits: np.ndarray, calibration: dict[str, Any]
) -> None:
    """Refuse weights that do not belong to this robot, saying what differs.

    ``limits`` (n, 2) radians are the present safety limits of the learned joints; the model's
    ranges must lie inside them. ``calibration`` is the present calibration document: servo IDs
    and directions must match the ones the model was trained with (zero ticks may differ: the
    model works in URDF radians, so sim-trained weights run on the calibrated real arm).
    """
    meta = model.meta
    learned = [j.name for j in robot.learn_joints]
    if meta.get("robot") != robot.name:
        raise ModelMismatchError(
            f"weights are for robot {meta.get('robot')!r}, not {robot.name!r}: pass --weights "
            f"of a {robot.name} run or train one with `nicu-arm babble --robot {robot.name}`"
        )
    if model.joint_names != learned:
        raise ModelMismatchError(
            f"weights control joints {model.joint_names}, the robot config learns {learned}"
        )
    ranges = model.joint_ranges
    for name, (low, high), (lo_now, hi_now) in zip(learned, ranges, limits, strict=True):
        if low < lo_now - 1e-6 or high > hi_now + 1e-6:
            raise ModelMismatchError(
                f"{name}: the weights were trained over [{math.degrees(low):.1f}, "
                f"{math.degrees(high):.1f}] deg, but the limits now are "
                f"[{math.degrees(lo_now):.1f}, {math.degrees(hi_now):.1f}] deg: "
                "recalibrate or retrain"
            )
    trained = meta.get("calibration", {}).get("joints", {})
    present = calibration.get("joints", {})
    for name, joint in trained.items():
        now = present.get(name)
        same = now is not None and (now["servo_id"], now["direction"]) == (
            joint["servo_id"],
            joint["direction"],
        )
        if not same:
            raise ModelMismatchError(
                f"joint {name}: the weights were trained with servo ID {joint['servo_id']}, "
                f"direction {joint['direction']}; the present calibration has "
                f"{'no such joint' if now is None else (now['servo_id'], now['direction'])}"
            )


class Reacher:
    """Reaches goals with ``model`` on ``arm`` (or only plans, for dry runs).

    ``tolerance`` and ``workspace_margin`` in metres; ``gain`` (0, 1] damps the closed-loop goal
    shift; ``max_moves`` bounds the moves of one closed-loop reach.
    """

    def __init__(
        self,
        model: TrainedModel,
        arm: Arm,
        *,
        tolerance: float = 0.001,
        workspace_margin: float = WORKSPACE_MARGIN_M,
        gain: float = 1.0,
        max_moves: int = 6,
    ) -> None:
        self.model = model
        self.arm = arm
        self.tolerance = tolerance
        self.workspace_margin = workspace_margin
        self.gain = gain
        self.max_moves = max_moves
        self._columns = arm.learned_columns

    def admit(self, goal: np.ndarray, nearest: bool) -> tuple[np.ndarray, np.ndarray | None]:
        """The goal to reach and, if ``nearest`` replaced it, the requested one.

        Raises :class:`UnreachableGoalError` for a non-finite goal, or one farther than
        ``workspace_margin`` from every explored position (unless ``nearest``).
        """
        goal = np.asarray(goal, dtype=float).reshape(3)
        if not np.all(np.isfinite(goal)):
            raise UnreachableGoalError(f"goal {goal.tolist()} is not a finite point (metres)")
        explored = self.model.explored
        if not len(explored):
            return goal, None
        distances = np.linalg.norm(explored - goal, axis=1)
        closest = int(np.argmin(distances))
        if distances[closest] <= self.workspace_margin:
            return goal, None
        if nearest:
            return explored[closest].copy(), goal
        near = explored[closest]
        raise UnreachableGoalError(
            f"goal ({goal[0]:z.3f}, {goal[1]:z.3f}, {goal[2]:z.3f}) m is outside the explored "
            f"workspace: the nearest point the arm reached while learning is "
            f"({near[0]:z.3f}, {near[1]:z.3f}, {near[2]:z.3f}) m, {distances[closest] * 1000:.0f} "
            f"mm away (margin {self.workspace_margin * 1000:.0f} mm). Pass --nearest to go "
            "there instead"
        )

    def plan(self, goal: np.ndarray) -> np.ndarray:
        """Joint targets (all servo joints, radians) for ``goal``, checked against the limits and
        for collisions on the way from the present posture; nothing moves."""
        target = self.arm.with_learned(self.model.predict(goal))
        policy = self.arm.policy
        policy.check_limits(target)
        policy.check_collisions(policy.waypoints(self.arm.read_joints(), target))
        return target

    def reach(
        self,
        goal: np.ndarray,
        *,
        closed_loop: bool = True,
        nearest: bool = False,
        dry_run: bool = False,
    ) -> ReachResult:
        """Reach ``goal`` (metres, base frame); see the module docstring."""
        target, requested = self.admit(goal, nearest)
        columns = self._columns
        planned = self.plan(target)
        result = ReachResult(
            target, None, planned[columns], 0, self.tolerance * 1000, requested=requested
        )
        if dry_run:
            return result
        command = target.copy()
        best: tuple[float, np.ndarray, np.ndarray] | None = None
        for _ in range(self.max_moves if closed_loop else 1):
            joints = self.plan(command) if result.moves else planned
            moved = self.arm.move(joints)
            result.moves += 1
            error = target - moved.position
            error_mm = float(np.linalg.norm(error)) * 1000
            result.errors_mm.append(error_mm)
            if best is None or error_mm < best[0]:
                best = (error_mm, moved.position, moved.joints[columns])
            elif error_mm >= best[0]:  # no longer improving
                break
            if error_mm <= self.tolerance * 1000:
                break
            command = command + self.gain * error
        assert best is not None
        reached, joints = best[1], best[2]
        if result.errors_mm[-1] > best[0]:  # the last correction made it worse: go back
            moved = self.arm.move(self.arm.with_learned(best[2]))
            result.moves += 1
            reached, joints = moved.position, moved.joints[columns]
            result.errors_mm.append(float(np.linalg.norm(target - reached)) * 1000)
        result.reached, result.joints = reached, joints
        return result
