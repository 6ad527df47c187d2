"""Goal sets: reachable by construction, spacing of the fixed set, seen set from reached goals."""

from __future__ import annotations

import numpy as np

from nicu_arm.learning.evaluation import errors_mm, summarise
from nicu_arm.learning.goal_sets import dense_set, fixed_set, seen_set
from nicu_arm.learning.kinematic_arms import NicuChainArm


def test_dense_set_is_reachable_and_fixed_by_seed():
    arm = NicuChainArm()
    a = dense_set(arm.forward, arm.joint_ranges)
    assert a.shape == (1000, 3)
    np.testing.assert_array_equal(a, dense_set(arm.forward, arm.joint_ranges))


def test_fixed_set_spacing_and_size():
    arm = NicuChainArm()
    points = fixed_set(arm.forward, arm.joint_ranges, min_distance=0.05, max_points=110)
    d = np.linalg.norm(points[:, None] - points[None], axis=-1) + np.eye(len(points))
    assert 10 < len(points) <= 110 and d.min() >= 0.05
    assert len(fixed_set(arm.forward, arm.joint_ranges, 0.02, 25)) == 25


def test_seen_set_draws_distinct_reached_goals():
    reached = np.arange(600.0).reshape(200, 3)
    seen = seen_set(reached, np.random.default_rng(0), 110)
    assert len({tuple(p) for p in seen}) == 110
    assert all(tuple(p) in {tuple(r) for r in reached} for p in seen)


def test_errors_of_the_true_inverse_are_zero():
    arm = NicuChainArm()
    q = arm.joint_ranges.mean(axis=1)
    goals = arm.forward(np.tile(q, (5, 1)))
    stats = summarise(errors_mm(lambda g: np.tile(q, (len(g), 1)), arm.forward, goals))
    assert stats.max == 0.0
