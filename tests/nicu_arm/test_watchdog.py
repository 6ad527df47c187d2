"""The watchdog's load rule: an overload that lasts one way trips it, ringing does not."""

from __future__ import annotations

import pytest

from nicu_arm.errors import LoadLimitError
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
