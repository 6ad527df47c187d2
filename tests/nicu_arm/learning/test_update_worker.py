"""The update worker: the default method's updates in a second process give the same weights."""

from __future__ import annotations

import operator
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pytest
from threadpoolctl import threadpool_info

from nicu_arm.learning.babbling_run import BabblingRun
from nicu_arm.learning.evaluation import Evaluator
from nicu_arm.learning.goal_sets import dense_set, fixed_set
from nicu_arm.learning.kinematic_arms import NicuChainArm
from nicu_arm.learning.methods import make_method
from nicu_arm.learning.methods.path_babbling import distal_teacher_step
from nicu_arm.learning.mlp import MLP, Adam
from nicu_arm.learning.update_worker import (
    POLL_BEFORE_BLOCKING_S,
    UpdateWorker,
    worker_available,
)

pytestmark = pytest.mark.skipif(not worker_available(), reason="needs fork and two CPUs")


def _evaluator(arm: NicuChainArm) -> Evaluator:
    return Evaluator(
        arm.forward,
        dense=dense_set(arm.forward, arm.joint_ranges, 200),
        fixed=fixed_set(arm.forward, arm.joint_ranges, 0.05, 30, 2000),
    )


def _run(worker: bool) -> BabblingRun:
    arm = NicuChainArm()
    method = make_method("default", arm.joint_ranges, arm.home, seed=3)
    if worker:
        method.use_update_worker()
    return BabblingRun(arm, method, _evaluator(arm), eval_every_samples=100)


def test_updates_in_the_worker_give_the_same_weights_bit_for_bit(tmp_path: Path) -> None:
    in_process = _run(worker=False)
    in_process.run(500)
    split = _run(worker=True)
    split.run(250)
    split.save_checkpoint(tmp_path)
    split.method.close()
    arm = NicuChainArm()
    resumed = BabblingRun.resume(tmp_path, arm, _evaluator(arm), eval_every_samples=100)
    resumed.method.use_update_worker()
    resumed.run(250)
    a, b = in_process.method.state(), resumed.method.state()
    resumed.method.close()
    assert a[0].keys() == b[0].keys()
    for key in a[0]:
        np.testing.assert_array_equal(a[0][key], b[0][key], err_msg=key)
    assert a[1] == b[1]


def test_a_step_that_fails_in_the_worker_raises_here() -> None:
    optimizer = Adam(MLP([2, 3, 1], "tanh", "linear"))
    with UpdateWorker([optimizer], operator.truediv, 1, 4, 2, 1) as worker:
        worker.submit([(np.zeros((4, 2)), np.zeros((4, 1)))])
        with pytest.raises(RuntimeError, match=r"(?s)the update worker failed:.*TypeError"):
            worker.wait()
        worker.wait()  # reported once


def test_closing_ends_the_worker_and_keeps_the_weights() -> None:
    optimizer = Adam(MLP([2, 3, 1], "tanh", "linear"))
    before = optimizer.net.flat.copy()
    worker = UpdateWorker([optimizer], distal_teacher_step, 1, 4, 2, 1)
    process = worker._process
    worker.close()
    worker.close()
    assert not process.is_alive()
    np.testing.assert_array_equal(optimizer.net.flat, before)
    with pytest.raises(RuntimeError, match="closed"):
        worker.submit([(np.zeros((4, 2)), np.zeros((4, 1)))])


def _adam_step(optimizers: Sequence[Adam], x: np.ndarray, u: np.ndarray) -> None:
    optimizers[0].step(x, u)


def test_a_worker_idle_past_its_polling_takes_the_next_update() -> None:
    """After a pause longer than it polls its pipe the worker blocks on it, and wakes for the
    next update; the updates are the same as in-process."""
    rng = np.random.default_rng(2)
    batches = [(rng.normal(size=(4, 2)), rng.normal(size=(4, 1))) for _ in range(3)]
    here, there = (Adam(MLP([2, 3, 1], "tanh", "linear")) for _ in range(2))
    with UpdateWorker([there], _adam_step, 1, 4, 2, 1) as worker:
        for x, u in batches:
            here.step(x, u)
            worker.submit([(x, u)])
            time.sleep(3 * POLL_BEFORE_BLOCKING_S)
            worker.wait()
            np.testing.assert_array_equal(there.net.flat, here.net.flat)


def _record_blas_threads(optimizers: Sequence[Adam], x: np.ndarray, u: np.ndarray) -> None:
    x[0, 0] = max(info["num_threads"] for info in threadpool_info())  # the shared minibatch


def test_both_processes_keep_blas_to_one_thread_while_the_worker_runs() -> None:
    before = [info["num_threads"] for info in threadpool_info()]
    optimizer = Adam(MLP([2, 3, 1], "tanh", "linear"))
    with UpdateWorker([optimizer], _record_blas_threads, 1, 4, 2, 1) as worker:
        assert max(info["num_threads"] for info in threadpool_info()) == 1
        worker.submit([(np.zeros((4, 2)), np.zeros((4, 1)))])
        worker.wait()
        assert worker._x[0, 0, 0] == 1  # the worker's own count
    assert [info["num_threads"] for info in threadpool_info()] == before
