"""The watchdog's load rule: an overload that lasts one way trips it, ringing does not; and its
progress rule: a joint at rest short of its goal while its servo reports Moving stalls."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nicu_arm.errors import LoadLimitError, SafetyLimitError, StalledMoveError
from nicu_arm.robot_config import load_robot
from nicu_arm.safety import ServoReading, Watchdog

ROBOT = load_robot("nicu")
LIMIT = ROBOT.safety.max_load_percent  # 95 %
TRIP = ROBOT.safety.load_trip_time  # 0.5 s


def readings(load_on_first_joint: float) -> list[ServoReading]:
    """One reading per servo: the first at ``load_on_first_joint`` %, the others idle."""
    loads = [load_on_first_joint] + [0.0] * (len(ROBOT.joints) - 1)
    return [ServoReading(load, 30.0, 12.0) for load in loads]


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_a_load_held_one_way_past_the_trip_time_trips(sign: float) -> None:
    watchdog = Watchdog(ROBOT)
    for elapsed in (0.0, 0.035, 0.25, TRIP - 0.01):
        watchdog.check(readings(sign * 100.0), elapsed)
    with pytest.raises(LoadLimitError, match=ROBOT.joints[0].name):
        watchdog.check(readings(sign * 100.0), TRIP)


@pytest.mark.parametrize("interval", [0.005, 0.035, 0.1])
@pytest.mark.parametrize("readings_per_side", [1, 2])
def test_ringing_at_the_torque_limit_one_way_then_the_other_does_not_trip(
    interval: float, readings_per_side: int
) -> None:
    watchdog = Watchdog(ROBOT)
    for step in range(round(2 * TRIP / interval)):
        sign = -1.0 if (step // readings_per_side) % 2 else 1.0
        watchdog.check(readings(sign * 100.0), step * interval)


def test_the_count_starts_again_after_a_reading_below_the_limit() -> None:
    watchdog = Watchdog(ROBOT)
    watchdog.check(readings(100.0), 0.0)
    watchdog.check(readings(LIMIT - 1.0), 0.3)
    watchdog.check(readings(100.0), 0.4)
    watchdog.check(readings(100.0), 0.4 + TRIP - 0.01)  # 0.49 s over since 0.4: no trip
    with pytest.raises(LoadLimitError):
        watchdog.check(readings(100.0), 0.4 + TRIP)


# -- progress: a joint at rest short of its goal while its servo reports Moving ----------------

STALL = ROBOT.safety.stall_time  # 0.2 s
GOAL = np.zeros(len(ROBOT.joints))
MOVING_FIRST = np.array([True] + [False] * (len(ROBOT.joints) - 1))


def joints(first: float) -> np.ndarray:
    return np.array([first] + [0.0] * (len(ROBOT.joints) - 1))


def test_a_joint_at_rest_short_of_its_goal_stalls_after_the_stall_time() -> None:
    watchdog = Watchdog(ROBOT)
    short = -math.radians(1.5)
    for elapsed in (0.0, 0.05, 0.1, STALL - 0.01):
        watchdog.check_progress(joints(short), GOAL, MOVING_FIRST, elapsed)
    with pytest.raises(StalledMoveError, match=rf"{ROBOT.joints[0].name}.*\+1\.5 deg") as caught:
        watchdog.check_progress(joints(short), GOAL, MOVING_FIRST, STALL)
    assert isinstance(caught.value, SafetyLimitError)  # a refused move, for the learner
    assert caught.value.residual == pytest.approx(-short)


def test_a_joint_that_moves_or_settles_or_has_stopped_does_not_stall() -> None:
    moving_on, settling, stopped = Watchdog(ROBOT), Watchdog(ROBOT), Watchdog(ROBOT)
    for step in range(40):
        elapsed = step * 0.05  # 2 s
        moving_on.check_progress(joints(-0.5 + step * 0.01), GOAL, MOVING_FIRST, elapsed)
        settling.check_progress(joints(-math.radians(0.2)), GOAL, MOVING_FIRST, elapsed)
        stopped.check_progress(joints(-0.5), GOAL, ~MOVING_FIRST, elapsed)
