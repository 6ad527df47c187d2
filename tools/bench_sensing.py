"""The camera hand sensor against the simulator's truth, and camera-sensed babbling speed.

(a) ``sensing``: the learned joints are teleported to ``--poses`` uniform draws over their
    learning ranges (seeded; the wrist and gripper at home), and the camera sensor of
    ``--sensor camera`` measures the hand: the robot config's simulated camera renders the frame
    (TinyRenderer, only around the markers), ArUco finds the hand's marker (sub-pixel corners,
    IPPE pose), and the marker's pose is chained with the URDF camera pose and the marker's
    mount. Reported: detection rate, position error against the simulator's hand link (mean,
    median, p95, max, mm), and ms per frame (render + detection + pose);
(b) ``babble``: ``nicu-arm babble --sensor camera`` as the CLI runs it (bus, safety, physics,
    camera), ``--samples`` samples without the learner's test sets: samples per second, wall
    clock, and how many samples were skipped because the marker was not seen.

Targets (issue 12): >= 95 % detection and mean <= 3 mm at the default resolution; >= 50
camera-sensed babbling samples per second. Run from the repository root:

    python -m tools.bench_sensing [--poses 500] [--samples 1000] [--width W --height H]
        [--fov DEG] [--reality-gap SPEC]
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import tempfile
import time

import numpy as np

from nicu_arm.backends import open_session
from nicu_arm.errors import MarkerNotSeenError
from nicu_arm.learning import BabblingRun, make_method
from nicu_arm.learning.learned_joints import LearnedJoints
from nicu_arm.robot_config import RobotConfig, load_robot
from nicu_arm.simulator import SimSpec, create_virtual_hardware
from nicu_arm.vision.sim_camera import camera_rig, sim_camera_sensor
from tools.help_text import description

TARGET_DETECTION = 0.95
TARGET_MEAN_MM = 3.0
TARGET_SAMPLES_PER_S = 50.0


def _robot(args: argparse.Namespace) -> RobotConfig:
    robot = load_robot(args.robot)
    assert robot.camera is not None, f"{robot.name} has no camera section"
    changes = {
        key: value
        for key, value in (
            ("width", args.width),
            ("height", args.height),
            ("vertical_fov_deg", args.fov),
        )
        if value is not None
    }
    return dataclasses.replace(robot, camera=dataclasses.replace(robot.camera, **changes))


def bench_sensing(robot: RobotConfig, poses: int, seed: int) -> None:
    camera = robot.camera
    assert camera is not None
    hardware = create_virtual_hardware(robot)
    try:
        sensor = sim_camera_sensor(robot, camera_rig(hardware))
        world = hardware.pybullet_world()
        names = [j.urdf_joint for j in robot.learn_joints]
        ranges = np.array([j.limits for j in robot.learn_joints])
        rng = np.random.default_rng(seed)
        errors: list[float] = []
        seconds = 0.0
        for _ in range(poses):
            q = rng.uniform(ranges[:, 0], ranges[:, 1])
            world.set_joint_angles(dict(zip(names, q.tolist(), strict=True)))
            start = time.perf_counter()
            try:
                sensed = sensor.hand_position(q)
            except MarkerNotSeenError:
                seconds += time.perf_counter() - start
                continue
            seconds += time.perf_counter() - start
            errors.append(float(np.linalg.norm(sensed - hardware.hand_position())) * 1000)
    finally:
        hardware.close()
    e = np.array(errors)
    rate = len(e) / poses
    print(
        f"sensing  {robot.name}, {camera.width}x{camera.height}, {camera.vertical_fov_deg:g} deg "
        f"vertical FOV, noise {camera.noise_std:g} grey levels, blur {camera.blur_sigma_px:g} px, "
        f"marker {camera.marker.size_m * 1000:g} mm; {poses} poses over the learning ranges"
    )
    print(
        f"  detection {rate:.1%} ({len(e)}/{poses}; target >= {TARGET_DETECTION:.0%}), "
        f"{seconds / poses * 1000:.1f} ms per frame"
    )
    print(
        f"  hand error mm: mean {e.mean():.2f} (target <= {TARGET_MEAN_MM:g}), median "
        f"{np.median(e):.2f}, p95 {np.percentile(e, 95):.2f}, max {e.max():.2f}"
    )


def bench_babble(robot: RobotConfig, samples: int, gap: str | None, seed: int) -> None:
    port = SimSpec(robot.name, gap=gap).port_string()
    with open_session(robot, port, sensor="camera") as session:
        arm = LearnedJoints(session.arm)
        method = make_method("default", arm.joint_ranges, arm.home, seed=seed)
        run = BabblingRun(arm, method, None)
        start = time.perf_counter()
        run.run(samples)
        wall = time.perf_counter() - start
    unseen = run.fault_counts().get("skipped_MarkerNotSeenError", 0)
    print(
        f"babble   --sensor camera on {port}: {samples} samples in {wall:.1f} s = "
        f"{samples / wall:.1f} samples/s (target >= {TARGET_SAMPLES_PER_S:g}); "
        f"{unseen} skipped unseen, {run.failures} skipped in all"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=description(__doc__))
    parser.add_argument("--robot", default="nicu", help="robot name or YAML (default: nicu)")
    parser.add_argument("--poses", type=int, default=500, help="poses for (a) (default 500)")
    parser.add_argument("--samples", type=int, default=1000, help="samples for (b) (default 1000)")
    parser.add_argument("--width", type=int, help="image width, pixels (default: robot config)")
    parser.add_argument("--height", type=int, help="image height, pixels (default: config)")
    parser.add_argument(
        "--fov", type=float, help="vertical field of view, degrees (default: config)"
    )
    parser.add_argument("--reality-gap", metavar="SPEC", help="for (b): a perturbed simulated arm")
    parser.add_argument(
        "--seed",
        type=int,
        default=0,
        help="seed of the poses of (a) and of the babble of (b) (default: 0)",
    )
    args = parser.parse_args()
    robot = _robot(args)
    with tempfile.TemporaryDirectory() as home:  # the sim calibration, not the user's
        os.environ["NICU_ARM_HOME"] = home
        if args.poses:
            bench_sensing(robot, args.poses, args.seed)
        if args.samples:
            bench_babble(robot, args.samples, args.reality_gap, args.seed)


if __name__ == "__main__":
    main()
