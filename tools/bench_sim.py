"""Babbling samples per second on the simulated NICU right arm, three ways.

A babbling sample: change the four learned joints' goals by a small random step, let the arm move
until every servo has stopped, read the joints and the hand position. Measured

(a) ``protocol``: through the whole stack, as the learner will run it: ``hal.bus.Bus`` on the real
    ``dynamixel_sdk`` -> ``VirtualPortHandler`` -> ``VirtualBus`` -> ``VirtualServo`` ->
    ``PyBulletWorld``. SYNC_WRITE of Goal Position, then BULK_READ of Present Position and
    Moving every ``--poll-ms`` of simulated time until no servo moves, then the hand position;
(b) ``bypass``: the same physics with the protocol bypassed: ``PyBulletJoint.command`` and
    ``PyBulletWorld.advance`` directly, stepping until no shaft moves;
(c) ``kinematic``: no dynamics: teleport the joints (``resetJointState``) and read the hand
    (``getLinkState``).

The thesis' V-REP setup managed about 7 samples/s. Run from the repository root:

    python -m tools.bench_sim [--samples 300] [--step-deg 1.0] [--poll-ms 4]
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import yaml

from firmware_config import ROBOTS_DIR
from hal.control_table import ControlTable, control_table
from hal.virtual.joint_model import DriveCommand
from hal.virtual.physics import PyBulletJoint, PyBulletWorld
from urdf import URDF_DIR

THESIS_SAMPLES_PER_S = 7.0
TICK = 2 * math.pi / 4096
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


def load_nicu() -> tuple[dict[str, Any], list[JointSpec]]:
    config = yaml.safe_load((ROBOTS_DIR / "nicu.yaml").read_text())
    specs = []
    for j in config["joints"]:
        d, off = j["direction"], j["sim_mounting_offset"]
        ends = [round(d * math.radians(a) / TICK + off) for a in j["limits_deg"]]
        specs.append(
            JointSpec(
                name=j["name"],
                servo_id=j["servo_id"],
                table=control_table(j["model"]),
                urdf_joint=j["urdf_joint"],
                direction=d,
                offset=off,
                home_ticks=round(d * math.radians(config["home_deg"][j["name"]]) / TICK + off),
                lo_ticks=min(ends),
                hi_ticks=max(ends),
                learn=bool(j["learn"]),
            )
        )
    return config, specs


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


def timed(samples: int, one: Callable[[], None]) -> tuple[float, float]:
    """(samples/s, seconds) for ``samples`` calls of ``one``."""
    start = time.perf_counter()
    for _ in range(samples):
        one()
    elapsed = time.perf_counter() - start
    return samples / elapsed, elapsed


def bench_protocol(
    specs: list[JointSpec], samples: int, step_deg: float, poll_ms: float, torque_limit: int
) -> tuple[float, float]:
    from hal.bus import Bus
    from hal.ports import VirtualPortHandler
    from hal.virtual.bus import VirtualBus
    from hal.virtual.servo import VirtualServo

    world, joints = make_world(specs)
    servos = [
        VirtualServo(
            s.table.model,
            servo_id=s.servo_id,
            baudrate=BAUDRATE,
            joint=joints[s.name],
            overrides={"return_delay_time": 0},
        )
        for s in specs
    ]
    vbus = VirtualBus(servos, world)
    bus = Bus(VirtualPortHandler(vbus), BAUDRATE)
    table = specs[0].table  # Goal Position etc. share addresses on MX-28 and MX-64
    ids = {s.name: s.servo_id for s in specs}
    bus.sync_write(table, "torque_limit", {i: torque_limit for i in ids.values()})
    bus.sync_write(table, "goal_position", {s.servo_id: s.home_ticks for s in specs})
    bus.sync_write(table, "torque_enable", {i: 1 for i in ids.values()})
    vbus.wait(0.5)
    walk = GoalWalk(specs, step_deg, seed=0)
    request = {s.servo_id: (s.table, ("present_position", "moving")) for s in specs}
    poll = poll_ms / 1000

    def one() -> None:
        goals = walk.next()
        bus.sync_write(table, "goal_position", {ids[n]: g for n, g in goals.items()})
        while True:
            vbus.wait(poll)
            values = bus.bulk_read(request)
            if not any(v["moving"] for v in values.values()):
                break
        world.link_position("r_hand")

    with world:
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
                    max_speed=physics.no_load_speed_rpm * 2 * math.pi / 60,
                    max_torque=torque_limit / 1023 * physics.stall_torque_nm,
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
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--samples", type=int, default=300)
    parser.add_argument("--step-deg", type=float, default=1.0, help="max goal change per joint")
    parser.add_argument("--poll-ms", type=float, default=4.0, help="simulated time between polls")
    parser.add_argument("--torque-limit", type=int, default=800, help="Torque Limit, 0-1023")
    args = parser.parse_args(argv)
    _, specs = load_nicu()
    print(
        f"NICU right arm, {args.samples} samples, goal steps up to ±{args.step_deg}° per learned "
        f"joint, Torque Limit {args.torque_limit}"
    )
    try:
        rate, elapsed = bench_protocol(
            specs, args.samples, args.step_deg, args.poll_ms, args.torque_limit
        )
    except ImportError as error:
        print(f"(a) full protocol path:    not run ({error})")
    else:
        print(
            f"(a) full protocol path:    {rate:8.0f} samples/s  ({elapsed:.2f} s, "
            f"poll every {args.poll_ms} ms simulated)"
        )
    rate, elapsed = bench_bypass(specs, args.samples, args.step_deg, args.torque_limit)
    print(f"(b) protocol bypassed:     {rate:8.0f} samples/s  ({elapsed:.2f} s)")
    rate, elapsed = bench_kinematic(specs, args.samples * 10, args.step_deg)
    print(f"(c) kinematic only:        {rate:8.0f} samples/s  ({elapsed:.2f} s)")
    print(f"thesis (V-REP):            {THESIS_SAMPLES_PER_S:8.0f} samples/s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
