"""What every trial of a sweep shares: :class:`Setup` (robot, backend, method, budget, seeds,
objective, test cadence), and the job of one seed of a trial.

Its own module so that :mod:`.study`, which runs a sweep, and :mod:`.outputs`, which writes its
files, both use it without importing each other.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from nicu_arm.errors import SweepError
from nicu_arm.sweep.choices import OBJECTIVES
from nicu_arm.sweep.space import to_hyper
from nicu_arm.sweep.trial import Job

__all__ = ["Setup"]


@dataclass(frozen=True)
class Setup:
    """What every trial of a study shares; ``arm`` is the backend (one of
    :data:`~nicu_arm.sweep.choices.BACKENDS`); see :class:`nicu_arm.sweep.trial.Job` for units."""

    robot: str
    arm: str
    method: str
    samples: int
    seeds: tuple[int, ...]
    objective: str = "mean-over-tests"
    test_every: int = 0  # 0: samples // 25 (2,000 of 50,000 as in the thesis)
    settle: float = 0.2

    def __post_init__(self) -> None:
        if self.objective not in OBJECTIVES:
            raise SweepError(
                f"unknown objective {self.objective!r}; choose one of {list(OBJECTIVES)}"
            )
        if not self.seeds:
            raise SweepError("a sweep needs at least one seed")
        if self.samples < 1:
            raise SweepError(f"--samples must be at least 1, got {self.samples}")

    @property
    def every(self) -> int:
        """Samples between tests."""
        return self.test_every or max(1, self.samples // 25)

    def job(self, params: dict[str, Any], seed: int) -> Job:
        """The job of one seed of the trial at ``params``."""
        hyper = {name: to_hyper(name, value) for name, value in params.items()}
        return Job(
            self.robot, self.arm, self.method, hyper, seed, self.samples, self.every, self.settle
        )
