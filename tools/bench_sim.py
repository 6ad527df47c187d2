"""Babbling samples per second on the simulated NICU right arm, four ways.

A babbling sample: change the four learned joints' goals by a small random step, let the arm move
until every servo has stopped, read the joints and the hand position. Measured

(a) ``protocol loop``: the babbling step on the bus alone: ``hal.bus.Bus`` on the real
    ``dynamixel_sdk`` -> ``VirtualPortHandler`` -> ``VirtualBus`` -> ``VirtualServo`` ->
    ``PyBulletWorld``; a SYNC_WRITE of Goal Position (ticks), then every ``--poll-ms`` of
    simulated time a BULK_READ of Present Position and Moving until no servo moves, then the
    hand position;
(a') ``Arm.move``: through the whole stack, exactly as the learner runs it:
    ``nicu_arm.backends.open_session(load_robot("nicu"), "sim:nicu")`` and
    ``session.arm.move(target, limits="saturate")``: safety (limits, step clamp, collision
    check, watchdog), calibration,
    ``hal.bus.Bus`` on the real ``dynamixel_sdk`` -> ``VirtualPortHandler`` -> ``VirtualBus`` ->
    ``VirtualServo`` -> ``PyBulletWorld``. A BULK_READ of the present joints, a SYNC_WRITE of Goal
    Position, BULK_READs of Present Position .. Moving until no servo moves (see ``Arm._settle``),
    then the hand position. The sim calibration is made in a temporary directory;
    also reported: the tracking error (ticks) between target and measured joints after a move;
(b) ``bypass``: the same physics with the protocol bypassed: ``PyBulletJoint.command`` and
    ``PyBulletWorld.advance`` directly, stepping until no shaft moves;
(c) ``kinematic``: no dynamics: teleport the joints (``resetJointState``) and read the hand
    (``getLinkState``).

The thesis' V-REP setup managed about 7 samples/s. Run from the repository root:

    python -m tools.bench_sim [--samples 2000] [--step-deg 1.0] [--poll-ms 20]
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from hal.control_table import ControlTable, control_table
from hal.units import RPM_TO_RAD_S, TORQUE_FULL_SCALE, radians_to_ticks
from hal.virtual.joint_model import DriveCommand
from nicu_arm.robot_config import JointConfig, load_robot
from nicu_arm.simulator import PyBulletJoint, PyBulletWorld
from tools.help_text import description
from urdf import URDF_DIR

THESIS_SAMPLES_PER_S = 7.0
TICK = 2 * math.pi / 4096  # radians per tick of the MX servos the benchmark drives
BAUDRATE = 1_000_000


@dataclass(frozen=True)
class JointSpec:
    name: str
    servo_id: int
    table: ControlTable
    urdf_joint: str
    direction: int
    offset: int
    home_ticks: int
    lo_ticks: int
    hi_ticks: int
    learn: bool


def load_nicu() -> list[JointSpec]:
    """The NICU's joints as the benchmark drives them: ticks of home and of the limits."""
    robot = load_robot("nicu")
    specs = []
    for j in robot.joints:
        table = control_table(j.model)
        ticks = table.physical.ticks_per_revolution

        def tick_of(angle: float, j: JointConfig = j, ticks: int = ticks) -> int:
            return j.sim_mounting_offset + radians_to_ticks(j.direction * angle, ticks)

        ends = [tick_of(a) for a in j.limits]
        specs.append(
            JointSpec(
                name=j.name,
                servo_id=j.servo_id,
                table=table,
                urdf_joint=j.urdf_joint,
                direction=j.direction,
                offset=j.sim_mounting_offset,
                home_ticks=tick_of(robot.home[j.name]),
                lo_ticks=min(ends),
                hi_ticks=max(ends),
                learn=j.learn,
            )
        )
    return specs


def make_world(specs: list[JointSpec]) -> tuple[PyBulletWorld, dict[str, PyBulletJoint]]:
    world = PyBulletWorld(URDF_DIR / "nicu.urdf")
    joints = {
        s.name: world.add_joint(
            s.urdf_joint, s.direction, s.offset, s.table.physical, s.home_ticks * TICK
        )
        for s in specs
    }
    return world, joints


class GoalWalk:
    """Small random goal steps (ticks) of the learned joints, kept inside their ranges."""

    def __init__(self, specs: list[JointSpec], step_deg: float, seed: int) -> None:
        self.specs = specs
        self.step = math.radians(step_deg) / TICK
        self.rng = np.random.default_rng(seed)
        self.goals = {s.name: s.home_ticks for s in specs}

    def next(self) -> dict[str, int]:
        for s in self.specs:
            if s.learn:
                goal = self.goals[s.name] + round(self.rng.uniform(-self.step, self.step))
                self.goals[s.name] = min(max(goal, s.lo_ticks), s.hi_ticks)
        return dict(self.goals)


DEFAULT_STEP_DEG = 1.0
"""Largest goal change per learned joint and sample, degrees."""
DEFAULT_POLL_MS = 20.0
"""Simulated time between the polls of loop (a), milliseconds."""
DEFAULT_TORQUE_LIMIT = 800
"""Torque Limit register (0-1023) of loops (a) and (b)."""


def timed(samples: int, one: Callable[[], None]) -> tuple[float, float]:
    """(samples/s, seconds) for ``samples`` calls of ``one``."""
    start = time.perf_counter()
    for _ in range(samples):
        one()
    elapsed = time.perf_counter() - start
    return samples / elapsed, elapsed


def bench_protocol(samples: int, step_deg: float) -> tuple[float, float, float, float]:
    """(samples/s, seconds, mean and max tracking error in ticks) through ``Arm.move``."""
    from nicu_arm.backends import open_session
    from nicu_arm.robot_config import load_robot

    robot = load_robot("nicu")
    rng = np.random.default_rng(0)
    learn = np.array([j.learn for j in robot.joints])
    low = np.array([j.limits[0] for j in robot.joints])
    high = np.array([j.limits[1] for j in robot.joints])
    step = math.radians(step_deg)
    saved = os.environ.get("NICU_ARM_HOME")
    with tempfile.TemporaryDirectory() as home:
        os.environ["NICU_ARM_HOME"] = home  # the sim calibration goes here, not into ~/.local
        try:
            with open_session(robot, f"sim:{robot.name}") as session:
                arm = session.arm
                target = np.array([robot.home[j.name] for j in robot.joints])
                arm.move(target)
                errors: list[float] = []

                def one() -> None:
                    nonlocal target
                    target = np.clip(
                        target + learn * rng.uniform(-step, step, len(target)), low, high
                    )
                    result = arm.move(target, limits="saturate")
                    errors.append(float(np.max(np.abs(result.joints - target))))

                rate, elapsed = timed(samples, one)
        finally:
            if saved is None:
                os.environ.pop("NICU_ARM_HOME", None)
            else:
                os.environ["NICU_ARM_HOME"] = saved
    return rate, elapsed, float(np.mean(errors)) / TICK, max(errors) / TICK


def bench_protocol_loop(
    specs: list[JointSpec], samples: int, step_deg: float, torque_limit: int, poll_ms: float
) -> tuple[float, float]:
    """(samples/s, seconds) of the bare protocol loop: SYNC_WRITE of Goal Position, then every
    ``poll_ms`` of simulated time a BULK_READ of Present Position and Moving until no servo
    moves, then the hand position. No safety layer, no calibration: goals are in ticks."""
    from hal.bus import Bus
    from hal.virtual.port import open_virtual_port
    from nicu_arm.robot_config import load_robot
    from nicu_arm.simulator import build_virtual_hardware

    table = specs[0].table
    ids = [s.servo_id for s in specs]
    request = {s.servo_id: (s.table, ["present_position", "moving"]) for s in specs}
    walk = GoalWalk(specs, step_deg, seed=0)
    with build_virtual_hardware(load_robot("nicu")) as hardware:
        bus = Bus(open_virtual_port(hardware.bus, BAUDRATE), BAUDRATE)
        bus.sync_write(table, "torque_limit", dict.fromkeys(ids, torque_limit))
        bus.sync_write(table, "goal_position", {s.servo_id: s.home_ticks for s in specs})
        bus.sync_write(table, "torque_enable", dict.fromkeys(ids, 1))
        hardware.bus.wait(1.0)

        def one() -> None:
            goals = walk.next()
            bus.sync_write(table, "goal_position", {s.servo_id: goals[s.name] for s in specs})
            while True:
                hardware.bus.wait(poll_ms / 1000)
                if not any(v["moving"] for v in bus.bulk_read(request).values()):
                    break
            hardware.hand_position()

        return timed(samples, one)


def bench_bypass(
    specs: list[JointSpec], samples: int, step_deg: float, torque_limit: int
) -> tuple[float, float]:
    world, joints = make_world(specs)
    walk = GoalWalk(specs, step_deg, seed=0)

    def send(goals: dict[str, int]) -> None:
        for s in specs:
            physics = s.table.physical
            joints[s.name].command(
                DriveCommand(
                    torque_enabled=True,
                    goal_angle=goals[s.name] * TICK,
                    max_speed=physics.no_load_speed_rpm * RPM_TO_RAD_S,
                    max_torque=torque_limit / TORQUE_FULL_SCALE * physics.stall_torque_nm,
                    p_gain=32,
                    i_gain=0,
                    d_gain=0,
                )
            )

    send(walk.goals)
    world.advance(0.5)

    def one() -> None:
        send(walk.next())
        while True:
            world.advance(world.time_step)
            states = [j.state() for j in joints.values()]
            if not any(s.moving for s in states):
                break
        world.link_position("r_hand")

    with world:
        return timed(samples, one)


def bench_kinematic(specs: list[JointSpec], samples: int, step_deg: float) -> tuple[float, float]:
    world, joints = make_world(specs)
    walk = GoalWalk(specs, step_deg, seed=0)

    def one() -> None:
        goals = walk.next()
        world.set_joint_angles(
            {s.urdf_joint: joints[s.name].joint_angle(goals[s.name] * TICK) for s in specs}
        )
        world.link_position("r_hand")

    with world:
        return timed(samples, one)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=description(__doc__))
    parser.add_argument(
        "--samples", type=int, default=2000, help="babbling samples per path (default: 2000)"
    )
    parser.add_argument(
        "--step-deg", type=float, default=DEFAULT_STEP_DEG, help="max goal change per joint"
    )
    parser.add_argument(
        "--poll-ms",
        type=float,
        default=DEFAULT_POLL_MS,
        help="simulated time between polls in loop (a)",
    )
    parser.add_argument(
        "--torque-limit",
        type=int,
        default=DEFAULT_TORQUE_LIMIT,
        help="Torque Limit (0-1023) of loops (a) and (b)",
    )
    args = parser.parse_args(argv)
    specs = load_nicu()
    print(
        f"NICU right arm, {args.samples} samples, goal steps up to ±{args.step_deg}° per learned "
        f"joint, Torque Limit {args.torque_limit}"
    )
    rate, elapsed = bench_protocol_loop(
        specs, args.samples, args.step_deg, args.torque_limit, args.poll_ms
    )
    print(
        f"(a) protocol loop:         {rate:8.0f} samples/s  ({elapsed:.2f} s; SYNC_WRITE, "
        f"BULK_READ every {args.poll_ms:g} ms simulated until stopped, hand position)"
    )
    rate, elapsed, mean_error, max_error = bench_protocol(args.samples, args.step_deg)
    print(
        f"(a') Arm.move with safety: {rate:8.0f} samples/s  ({elapsed:.2f} s; open_session(nicu, "
        f"'sim:nicu'); tracking error mean {mean_error:.2f}, max {max_error:.2f} ticks)"
    )
    rate, elapsed = bench_bypass(specs, args.samples, args.step_deg, args.torque_limit)
    print(f"(b) protocol bypassed:     {rate:8.0f} samples/s  ({elapsed:.2f} s)")
    rate, elapsed = bench_kinematic(specs, args.samples * 10, args.step_deg)
    print(f"(c) kinematic only:        {rate:8.0f} samples/s  ({elapsed:.2f} s)")
    print(f"thesis (V-REP):            {THESIS_SAMPLES_PER_S:8.0f} samples/s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
