"""Evaluate an inverse model on goal sets and keep the learning curve.

A model maps goals (N, 3) metres → joints (N, n) radians (clipped to the ranges); the reached
positions come from a ground-truth ``forward``; errors are Euclidean distances, reported in mm.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from nicu_arm.atomic import atomic_write_text
from nicu_arm.learning.goal_sets import ForwardFn, seen_set

__all__ = ["CurvePoint", "ErrorStats", "Evaluator", "LearningCurve", "errors_mm", "summarise"]

PredictFn = Callable[[np.ndarray], np.ndarray]


@dataclass(frozen=True)
class ErrorStats:
    """Summary of per-goal errors in millimetres."""

    mean: float
    median: float
    p95: float
    max: float


@dataclass(frozen=True)
class CurvePoint:
    """One evaluation: after ``samples`` movements and ``lines`` lines, on goal set ``set``."""

    samples: int
    lines: int
    set: str
    mean: float
    median: float
    p95: float
    max: float


def errors_mm(predict: PredictFn, forward: ForwardFn, goals: np.ndarray) -> np.ndarray:
    """Per-goal reach errors (N,) in mm: ``‖forward(predict(goals)) − goals‖``."""
    reached = np.asarray(forward(predict(goals)), dtype=float)
    return 1000.0 * np.linalg.norm(reached - goals, axis=1)


def summarise(errors: np.ndarray) -> ErrorStats:
    """Mean, median, 95th percentile and max of errors (mm)."""
    return ErrorStats(
        mean=float(np.mean(errors)),
        median=float(np.median(errors)),
        p95=float(np.percentile(errors, 95)),
        max=float(np.max(errors)),
    )


class LearningCurve:
    """Evaluations in order; rows as dicts, CSV writing."""

    fields = ("samples", "lines", "set", "mean", "median", "p95", "max")

    def __init__(self, points: list[CurvePoint] | None = None) -> None:
        self.points: list[CurvePoint] = list(points or [])

    def add(self, samples: int, lines: int, name: str, stats: ErrorStats) -> CurvePoint:
        """Append one evaluation result."""
        point = CurvePoint(samples, lines, name, stats.mean, stats.median, stats.p95, stats.max)
        self.points.append(point)
        return point

    def rows(self) -> list[dict[str, object]]:
        """JSON-able rows."""
        return [asdict(p) for p in self.points]

    @classmethod
    def from_rows(cls, rows: list[dict[str, object]]) -> LearningCurve:
        """Rebuild from :meth:`rows`."""
        return cls([CurvePoint(**row) for row in rows])  # type: ignore[arg-type]

    def series(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """``(samples, mean_mm)`` arrays for one goal set."""
        pts = [p for p in self.points if p.set == name]
        return np.array([p.samples for p in pts]), np.array([p.mean for p in pts])

    def write_csv(self, path: str | Path) -> Path:
        """Write the curve as CSV with a header row; returns the path."""
        path = Path(path)
        buffer = io.StringIO(newline="")
        writer = csv.DictWriter(buffer, fieldnames=self.fields)
        writer.writeheader()
        writer.writerows(self.rows())
        atomic_write_text(path, buffer.getvalue())
        return path


class Evaluator:
    """Evaluates on the dense and fixed sets, and on a seen set redrawn at each evaluation."""

    def __init__(
        self,
        forward: ForwardFn,
        dense: np.ndarray | None = None,
        fixed: np.ndarray | None = None,
        seen_count: int = 110,
        seed: int = 777,
    ) -> None:
        self.forward = forward
        self.sets: dict[str, np.ndarray] = {}
        if dense is not None:
            self.sets["dense"] = np.asarray(dense, dtype=float)
        if fixed is not None:
            self.sets["fixed"] = np.asarray(fixed, dtype=float)
        self.seen_count = seen_count
        self.rng = np.random.default_rng(seed)

    def evaluate(
        self, predict: PredictFn, reached: np.ndarray | None = None
    ) -> dict[str, ErrorStats]:
        """Error statistics per set; ``reached`` (N, 3) m feeds the seen set when given."""
        goals = dict(self.sets)
        if reached is not None and len(reached):
            goals["seen"] = seen_set(reached, self.rng, self.seen_count)
        return {name: summarise(errors_mm(predict, self.forward, g)) for name, g in goals.items()}
