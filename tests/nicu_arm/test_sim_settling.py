"""Why the simulated NICU moves at 100 Moving Speed units and not at the no-load speed: babbling
steps settle sooner (firmware_config/robots/nicu.yaml)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from hal.control_table import control_table
from nicu_arm.backends import open_session
from nicu_arm.robot_config import RobotConfig, load_robot

STEP_RAD = 0.05  # the default learner's largest step per joint
POLL_S = 0.004  # one physics step


def settle_times(robot: RobotConfig, steps: np.ndarray) -> np.ndarray:
    """Seconds (simulated) until no servo reports Moving after each goal step, polled every
    physics step through the bus: out from home by each row of ``steps`` (radians on the learned
    joints) and back."""
    with open_session(robot, f"sim:{robot.name}") as session:
        arm, bus = session.arm, session.bus
        home = np.array([robot.home[j.name] for j in robot.joints])
        arm.move(home)
        tables = {j.servo_id: control_table(j.model) for j in robot.joints}
        clock = session.simulator.bus
        times = []
        for offset in [offset for step in steps for offset in (step, 0.0 * step)]:
            target = home.copy()
            target[arm.learned_columns] += offset
            ticks = {
                j.servo_id: session.calibration.joint(j.name).to_ticks(float(angle))
                for j, angle in zip(robot.joints, target, strict=True)
            }
            bus.sync_write(tables, "goal_position", ticks)
            start = clock.now
            while True:
                clock.elapse(POLL_S)
                moving = bus.bulk_read({sid: (table, ["moving"]) for sid, table in tables.items()})
                if not any(values["moving"] for values in moving.values()):
                    break
                assert clock.now - start < 1.0, "a babbling step did not settle within 1 s"
            times.append(clock.now - start)
        return np.array(times)


def test_babbling_steps_settle_sooner_at_the_configured_speed_than_at_the_no_load_speed(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("NICU_ARM_HOME", str(tmp_path))
    robot = load_robot("nicu")
    assert robot.safety.moving_speed == robot.safety.serial_moving_speed  # as on the real arm
    rng = np.random.default_rng(0)
    steps = rng.uniform(-STEP_RAD, STEP_RAD, (20, 4))
    configured = settle_times(robot, steps)
    no_load = settle_times(
        dataclasses.replace(robot, safety=dataclasses.replace(robot.safety, moving_speed=0)), steps
    )
    assert configured.mean() < 0.8 * no_load.mean()
    assert configured.max() < 0.08 < no_load.max()
