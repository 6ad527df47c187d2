"""Reaching benchmark on the NICU dense set: closed loop, open loop, latency, and PyBullet's IK.

Prints, for goals of the dense set (1,000 reachable goals from uniform joint sampling, fixed
seed):

* closed-loop and open-loop reaching on the simulator through the whole stack (``Reacher`` →
  safety → ``Arm`` → ``Bus`` → dynamixel_sdk → virtual bus → PyBullet), error in mm;
* open-loop inference time per goal (one ``predict`` call per goal);
* ``nicu-arm reach X Y Z`` wall time from process start to result;
* PyBullet's numerical IK (``calculateInverseKinematics`` on the same URDF, which knows the
  model) on the same goals: error and time per goal, and how many of its solutions lie inside
  the learning ranges.

Weights: ``--weights FILE``, or trained here with ``default`` for ``--train-samples`` on the
NICU's forward kinematics (the learner only sees ``move(q) -> position``; the kinematic arm
stands in for the simulator to save time, and the reaching itself runs on the simulator).
Run from the repository root:

    python -m tools.bench_reach [--weights FILE | --train-samples 100000] [--goals 200]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pybullet as p

from nicu_arm.backends import open_session
from nicu_arm.learning import BabblingRun, load_model, make_method
from nicu_arm.learning.goal_sets import dense_set
from nicu_arm.learning.model import TrainedModel
from nicu_arm.learning.run_setup import evaluator_for, ground_truth
from nicu_arm.reach import Reacher
from nicu_arm.robot_config import RobotConfig, load_robot
from tools.help_text import description


class KinematicArm:
    """The learned joints of a robot with the hand from forward kinematics."""

    def __init__(self, robot: RobotConfig) -> None:
        self.joint_ranges = np.array([j.limits for j in robot.learn_joints])
        self.home = np.array([robot.home[j.name] for j in robot.learn_joints])
        self._forward = ground_truth(robot)

    def move(self, q: np.ndarray) -> np.ndarray:
        return self._forward(q)


def train(robot: RobotConfig, samples: int, out: Path, seed: int) -> Path:
    arm = KinematicArm(robot)
    method = make_method("default", arm.joint_ranges, arm.home, seed=seed)
    run = BabblingRun(arm, method, evaluator_for(robot, arm.joint_ranges))
    started = time.perf_counter()
    run.run(samples)
    print(
        f"trained default on {samples} samples in {time.perf_counter() - started:.0f} s; "
        f"dense mean {run.last_evaluation['dense'].mean:.2f} mm (kinematic evaluation)"
    )
    path = out / "weights.npz"
    run.save_model(path, robot=robot.name, joint_names=[j.name for j in robot.learn_joints])
    return path


def stats(errors: list[float]) -> str:
    values = np.array(errors)
    return (
        f"mean {values.mean():6.2f}  median {np.median(values):6.2f}  "
        f"p95 {np.percentile(values, 95):6.2f}  max {values.max():7.2f} mm"
    )


def reach_on_sim(
    robot: RobotConfig, model: TrainedModel, goals: np.ndarray, closed_loop: bool
) -> tuple[list[float], list[int], float]:
    errors, moves = [], []
    with open_session(robot, f"sim:{robot.name}") as session:
        reacher = Reacher(model, session.arm, tolerance=0.001)
        started = time.perf_counter()
        for goal in goals:
            result = reacher.reach(goal, closed_loop=closed_loop, nearest=True)
            assert result.error_mm is not None
            errors.append(result.error_mm)
            moves.append(result.moves)
        elapsed = time.perf_counter() - started
    return errors, moves, elapsed / len(goals)


def inference_time(model: TrainedModel, goals: np.ndarray) -> float:
    model.predict(goals[0])
    started = time.perf_counter()
    for goal in goals:
        model.predict(goal)
    return (time.perf_counter() - started) / len(goals)


def cli_latency(weights: Path, goal: np.ndarray, repeats: int = 3) -> float:
    times = []
    for _ in range(repeats):
        started = time.perf_counter()
        subprocess.run(
            [
                sys.executable,
                "-m",
                "nicu_arm",
                "reach",
                *(f"{v:.4f}" for v in goal),
                "--weights",
                str(weights),
            ],
            check=False,
            capture_output=True,
        )
        times.append(time.perf_counter() - started)
    return statistics.median(times)


def pybullet_ik(
    robot: RobotConfig, goals: np.ndarray, forward: Callable[[np.ndarray], np.ndarray]
) -> tuple[list[float], float, float]:
    client = p.connect(p.DIRECT)
    body = p.loadURDF(str(robot.urdf_path), useFixedBase=True, physicsClientId=client)
    index = {
        p.getJointInfo(body, i, physicsClientId=client)[1].decode(): i
        for i in range(p.getNumJoints(body, physicsClientId=client))
    }
    hand = next(
        i
        for i in range(p.getNumJoints(body, physicsClientId=client))
        if p.getJointInfo(body, i, physicsClientId=client)[12].decode() == robot.hand_link
    )
    movable = [
        i
        for i in range(p.getNumJoints(body, physicsClientId=client))
        if p.getJointInfo(body, i, physicsClientId=client)[2] != p.JOINT_FIXED
    ]
    learned = [movable.index(index[j.urdf_joint]) for j in robot.learn_joints]
    ranges = np.array([j.limits for j in robot.learn_joints])
    errors, inside = [], 0
    started = time.perf_counter()
    solutions = [
        p.calculateInverseKinematics(
            body,
            hand,
            goal.tolist(),
            maxNumIterations=200,
            residualThreshold=1e-5,
            physicsClientId=client,
        )
        for goal in goals
    ]
    per_goal = (time.perf_counter() - started) / len(goals)
    for goal, solution in zip(goals, solutions, strict=True):
        q = np.array(solution)[learned]
        inside += bool(np.all((q >= ranges[:, 0] - 1e-9) & (q <= ranges[:, 1] + 1e-9)))
        reached = forward(q)
        errors.append(float(np.linalg.norm(reached - goal)) * 1000)
    p.disconnect(physicsClientId=client)
    return errors, per_goal, inside / len(goals)


def main() -> None:
    parser = argparse.ArgumentParser(description=description(__doc__))
    parser.add_argument(
        "--weights", type=Path, help="weights.npz to reach with (default: trained here)"
    )
    parser.add_argument(
        "--train-samples",
        type=int,
        default=100_000,
        help="samples of the default method on the NICU's kinematics, without --weights "
        "(default: 100000)",
    )
    parser.add_argument("--goals", type=int, default=200, help="dense-set goals reached on sim")
    parser.add_argument("--seed", type=int, default=0, help="seed of the training run (default: 0)")
    args = parser.parse_args()
    os.environ.setdefault("NICU_ARM_HOME", tempfile.mkdtemp(prefix="bench-reach-"))
    robot = load_robot("nicu")
    forward = ground_truth(robot)
    ranges = np.array([j.limits for j in robot.learn_joints])
    dense = dense_set(forward, ranges)
    goals = dense[: args.goals]
    weights = args.weights or train(robot, args.train_samples, Path(tempfile.mkdtemp()), args.seed)
    model = load_model(weights)
    print(f"weights {weights} ({model.meta['method']}, {model.meta['samples']} samples)")
    predicted = forward(model.predict(dense))
    open_loop_fk = np.linalg.norm(predicted - dense, axis=1) * 1000
    print(f"open loop, FK of the output, 1000 dense goals: {stats(list(open_loop_fk))}")
    errors, moves, per_goal = reach_on_sim(robot, model, goals, closed_loop=False)
    print(
        f"open loop on the simulator, {len(goals)} goals:  {stats(errors)}  "
        f"({per_goal * 1000:.0f} ms/goal)"
    )
    errors, moves, per_goal = reach_on_sim(robot, model, goals, closed_loop=True)
    print(
        f"closed loop on the simulator, {len(goals)} goals: {stats(errors)}  "
        f"moves mean {np.mean(moves):.2f}, {per_goal * 1000:.0f} ms/goal"
    )
    print(f"open-loop inference: {inference_time(model, dense) * 1e6:.1f} µs per goal")
    print(f"`nicu-arm reach` start to result: {cli_latency(weights, goals[0]):.2f} s (median of 3)")
    ik_errors, ik_time, ik_inside = pybullet_ik(robot, dense, forward)
    print(
        f"PyBullet calculateInverseKinematics, 1000 goals: {stats(ik_errors)}  "
        f"{ik_time * 1e6:.0f} µs/goal, {ik_inside:.0%} of solutions inside the learning ranges"
    )


if __name__ == "__main__":
    main()
