"""Every method is seeded and reproducible, makes progress, and skips failed measurements."""

from __future__ import annotations

import numpy as np
import pytest

from nicu_arm.errors import NicuArmError
from nicu_arm.learning.babbling_arm import GuardedArm
from nicu_arm.learning.babbling_run import BabblingRun
from nicu_arm.learning.evaluation import errors_mm
from nicu_arm.learning.goal_sets import dense_set
from nicu_arm.learning.kinematic_arms import NicuChainArm, PlanarArm
from nicu_arm.learning.methods import METHODS, make_method
from nicu_arm.learning.normalization import joints_from_unit


class FlakyArm:
    """Wraps an arm; raises :class:`NicuArmError` on the move numbers listed in ``fail_on``."""

    def __init__(self, arm: PlanarArm | NicuChainArm, fail_on: set[int]) -> None:
        self.arm = arm
        self.fail_on = fail_on
        self.joint_ranges = arm.joint_ranges
        self.home = arm.home
        self.calls = 0

    def move(self, q: np.ndarray) -> np.ndarray:
        """Move the wrapped arm, or fail on the scheduled call numbers (1-based)."""
        self.calls += 1
        if self.calls in self.fail_on:
            raise NicuArmError(f"simulated unclean measurement on call {self.calls}")
        return self.arm.move(q)


def _train(name: str, arm: PlanarArm | NicuChainArm, n: int, seed: int = 0, **hyper: object):
    method = make_method(name, arm.joint_ranges, arm.home, seed, **hyper)
    guard = GuardedArm(arm)
    while guard.moves < n:
        method.step(guard)
    return method


@pytest.mark.parametrize("name", sorted(METHODS))
def test_same_seed_gives_same_weights(name: str):
    a = _train(name, NicuChainArm(), 300, seed=5).model.net.params()
    b = _train(name, NicuChainArm(), 300, seed=5).model.net.params()
    c = _train(name, NicuChainArm(), 300, seed=6).model.net.params()
    for k in a:
        np.testing.assert_array_equal(a[k], b[k])
    assert any(not np.array_equal(a[k], c[k]) for k in a)


@pytest.mark.parametrize("name", sorted(METHODS))
def test_commands_stay_inside_ranges(name: str):
    arm = NicuChainArm()
    seen: list[np.ndarray] = []
    move = arm.move
    arm.move = lambda q: (seen.append(q), move(q))[1]  # type: ignore[method-assign]
    _train(name, arm, 200)
    q = np.array(seen)
    assert np.all(q >= arm.joint_ranges[:, 0]) and np.all(q <= arm.joint_ranges[:, 1])


def test_thesis_home_overfit_gives_home_everywhere():
    arm = NicuChainArm()
    method = _train("thesis", arm, 1)
    home_goal = arm.forward(arm.home)
    np.testing.assert_allclose(method.predict(home_goal)[0], arm.home, atol=2e-3)


@pytest.mark.parametrize("name", ["default", "thesis"])
def test_short_run_halves_dense_error_on_planar_arm(name: str):
    arm = PlanarArm()
    dense = dense_set(arm.forward, arm.joint_ranges, count=300)
    untrained = _train(name, arm, 1)
    before = errors_mm(untrained.predict, arm.forward, dense).mean()
    after = errors_mm(_train(name, PlanarArm(), 3000).predict, arm.forward, dense).mean()
    assert after < 0.5 * before


def test_failed_measurements_are_skipped_and_counted():
    arm = FlakyArm(NicuChainArm(), fail_on={3, 10, 11, 50})
    run = BabblingRun(arm, make_method("default", arm.joint_ranges, arm.home, 0))
    run.run(100)
    assert run.samples == 100 and run.failures == 4
    assert arm.calls == 104 and run.method.buffer.size == 100


def test_too_many_consecutive_failures_reraise():
    arm = FlakyArm(NicuChainArm(), fail_on=set(range(5, 100)))
    run = BabblingRun(
        arm, make_method("thesis", arm.joint_ranges, arm.home, 0), max_consecutive_failures=10
    )
    with pytest.raises(NicuArmError):
        run.run(50)
    assert run.samples == 4 and run.failures == 10


def test_unknown_method_and_hyper_parameter_are_rejected():
    arm = NicuChainArm()
    with pytest.raises(ValueError):
        make_method("nope", arm.joint_ranges, arm.home)
    with pytest.raises(ValueError):
        make_method("thesis", arm.joint_ranges, arm.home, learning_rat=0.1)


def test_default_makes_bounded_joint_steps_along_paths():
    arm = NicuChainArm()
    seen: list[np.ndarray] = []
    move = arm.move
    arm.move = lambda q: (seen.append(q), move(q))[1]  # type: ignore[method-assign]
    method = _train("default", arm, 1000)
    steps = np.abs(np.diff(np.array(seen), axis=0)).max(axis=1)
    assert steps.max() <= method.hyper["max_joint_step"] + 1e-12
    assert steps.mean() > 0.5 * method.hyper["max_joint_step"]  # it does move
    assert method.lines > 10 and method.goals.size > 0  # paths end; goal paths are made


def test_default_goal_paths_command_with_the_inverse_network_one_update_behind():
    """A goal path's command is G(goal) with G as it was before the latest sample's update; the
    update on each sample is then copied for the command after the next."""
    arm = NicuChainArm()
    commanded: list[np.ndarray] = []
    move = arm.move
    arm.move = lambda q: (commanded.append(q), move(q))[1]  # type: ignore[method-assign]
    # goal paths only, and a joint step that never binds: the command is the network's output
    method = make_method(
        "default", arm.joint_ranges, arm.home, seed=2, motor_path_share=0.0, max_joint_step=10.0
    )
    run = BabblingRun(arm, method)
    run.run(30)
    model = method.model
    command_net = method.command_net
    assert command_net is not model.net
    before = command_net.params(), model.net.params(), model.offset.copy(), model.scale
    goals_made = method.goals.size
    run.run(1)
    assert method.goals.size == goals_made + 1  # the step was on a goal path
    goal = method.goals.positions[goals_made]

    def command_with(params: dict[str, np.ndarray]) -> np.ndarray:
        command_net.set_params(params)
        x = (goal - before[2]) / before[3]
        unit = np.clip(model.unit_from_output(command_net.forward(x)), 0.0, 1.0)
        return joints_from_unit(unit, arm.joint_ranges)

    after = command_net.params()
    np.testing.assert_array_equal(commanded[-1], command_with(before[0]))
    assert not np.allclose(commanded[-1], command_with(before[1]))  # not the latest network
    for key, value in before[1].items():  # the copy for the next command: before this update
        np.testing.assert_array_equal(after[key], value)
        assert not np.array_equal(model.net.params()[key], value)


def test_default_state_without_the_command_copy_goes_on_from_the_network():
    """A checkpoint written before goal paths commanded one update behind has no copy of the
    network for the commands: the restored method commands with its inverse network as it is."""
    arm = NicuChainArm()
    method = _train("default", arm, 200)
    arrays, meta = method.state()
    older = {k: v for k, v in arrays.items() if not k.startswith("cmd/")}
    assert len(older) < len(arrays)
    restored = make_method("default", arm.joint_ranges, arm.home, seed=0)
    restored.load_state(older, meta)
    for key, value in restored.model.net.params().items():
        np.testing.assert_array_equal(restored.command_net.params()[key], value)
    run = BabblingRun(arm, restored)
    run.run(20)  # and it babbles on
    assert run.samples == 20
