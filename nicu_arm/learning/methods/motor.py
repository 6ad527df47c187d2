"""Random motor babbling: uniform joint samples, the same network and online BP as the thesis.

The classic baseline. With a redundant arm it averages incompatible solutions, which is what goal
babbling avoids. It has no lines; evaluate it every N samples.
"""

from __future__ import annotations

from typing import Any, ClassVar

from nicu_arm.learning.babbling_arm import GuardedArm, Sample
from nicu_arm.learning.methods.base import Method

__all__ = ["MotorBabbling"]


class MotorBabbling(Method):
    """Uniformly random joints inside the ranges; one online update per sample."""

    name = "motor"
    uses_lines = False
    defaults: ClassVar[dict[str, Any]] = {
        "hidden": [10],
        "activation": "sigmoid",
        "output": "sigmoid",
        "learning_rate": 0.717,
        "min_scale": 0.05,
    }

    def start(self, home_sample: Sample) -> None:
        """Train once on the home sample like any other."""
        self._train(home_sample)

    def explore(self, arm: GuardedArm) -> Sample | None:
        """Move to uniformly random joints and train on the observed pair."""
        q = self.rng.uniform(self.joint_ranges[:, 0], self.joint_ranges[:, 1])
        sample = arm.move(q)
        if sample is not None:
            self.observe(sample)
            self._train(sample)
        return sample

    def _train(self, sample: Sample) -> None:
        x = self.model.normalise_goal(sample.position)
        target = self.model.target_from_joints(sample.q)
        self.model.net.sgd_step(x, target, self.hyper["learning_rate"])
