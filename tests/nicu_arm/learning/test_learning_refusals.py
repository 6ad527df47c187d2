"""Infeasible regions: a move the safety layer refuses is skipped, and the run goes on."""

from __future__ import annotations

import numpy as np
import pytest

from nicu_arm.errors import CollisionError, NicuArmError
from nicu_arm.learning import BabblingRun, make_method
from nicu_arm.learning.babbling_arm import GuardedArm
from nicu_arm.learning.kinematic_arms import PlanarArm


class WallArm:
    """The kinematic planar arm with a wall: any posture with joint 2 above ``wall`` (radians)
    is refused with :class:`CollisionError` before anything moves, as the collision check does."""

    def __init__(self, wall: float) -> None:
        self.arm = PlanarArm()
        self.joint_ranges = self.arm.joint_ranges
        self.home = self.arm.home
        self.wall = wall
        self.refused = 0

    def move(self, q: np.ndarray) -> np.ndarray:
        if q[1] > self.wall:
            self.refused += 1
            raise CollisionError(f"move rejected: collision link_1/link_3 at joint 2 {q[1]:.3f}")
        return self.arm.move(q)


@pytest.mark.parametrize("method", ["default", "thesis", "rolf", "motor"])
def test_a_run_skips_refused_targets_and_finishes(method: str) -> None:
    """A third of joint 2's range is behind the wall: every method runs into it many times, skips
    each refused target, and still makes all its samples."""
    arm = WallArm(wall=np.pi / 4 / 3)  # joint 2 in [-45, 45] deg: (15, 45] refused
    learner = make_method(method, arm.joint_ranges, arm.home, seed=3)
    run = BabblingRun(arm, learner)
    run.run(2000)
    assert run.samples == 2000
    assert arm.refused > 10
    assert run.fault_counts()["skipped_CollisionError"] == arm.refused


def test_refusals_do_not_count_as_failures_in_a_row_but_have_their_own_limit() -> None:
    class Scripted:
        joint_ranges = np.array([[-1.0, 1.0]])
        home = np.array([0.0])

        def __init__(self, errors: list[NicuArmError | None]) -> None:
            self.errors = errors

        def move(self, q: np.ndarray) -> np.ndarray:
            error = self.errors.pop(0)
            if error is not None:
                raise error
            return np.zeros(3)

    # nine failures, a refusal, nine failures: never ten failures in a row
    script: list[NicuArmError | None] = [NicuArmError("x")] * 9 + [CollisionError("c")]
    script += [NicuArmError("x")] * 9 + [None]
    guarded = GuardedArm(Scripted(script), max_consecutive_failures=10)
    results = [guarded.move(np.zeros(1)) for _ in range(len(script))]
    assert results[-1] is not None and guarded.failures == 19
    assert guarded.skipped == {"NicuArmError": 18, "CollisionError": 1}

    refusing = GuardedArm(Scripted([CollisionError("c")] * 5), max_consecutive_refusals=5)
    for _ in range(4):
        assert refusing.move(np.zeros(1)) is None
    with pytest.raises(CollisionError):
        refusing.move(np.zeros(1))
