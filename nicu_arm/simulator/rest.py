"""A simulated robot at rest before its servos power on: a real arm at power-on rests where it
lies, so no client of the simulator may see the limp arm collapse from its URDF pose.

:func:`settle` steps a :class:`~nicu_arm.simulator.world.PyBulletWorld` with the drives in force
(at power-on every servo is limp) until it is at rest, then starts its clock at 0. The simulator
calls it when it builds a robot, before any servo answers.
"""

from __future__ import annotations

import logging
import math
from collections import deque

import numpy as np

from nicu_arm.simulator.world import PyBulletWorld

__all__ = ["REST_LIMIT_S", "REST_TOLERANCE_RAD", "REST_WINDOW_S", "settle"]

_log = logging.getLogger(__name__)

REST_WINDOW_S = 0.5
"""Simulated seconds over which no joint may have moved through more than
:data:`REST_TOLERANCE_RAD` for :meth:`PyBulletWorld.settle` to call the world at rest. A window,
not a speed: on the limp ideal motor the OMX's wrist creeps down at 0.02 rad/s while PyBullet
reports no speed, and its shoulder resting on its stop reads up to 0.05 rad/s while it stays
within a tick."""

REST_TOLERANCE_RAD = 2 * math.pi / 4096
"""The largest range (rad) any joint of a world at rest moves through in :data:`REST_WINDOW_S`:
one tick of a 4096-tick servo (the limp ideal OMX's shoulder chatters through 0.85 of a tick
against its stop for as long as it is left there)."""

REST_LIMIT_S = 60.0
"""The most simulated time (s) :meth:`PyBulletWorld.settle` steps the world for. The slowest
shipped robot, the OMX on the ideal motor, comes to rest in 23 s (its limp wrist creeps down to
its stop); on the DC motor in 1.2 s."""


def settle(
    world: PyBulletWorld,
    *,
    window: float = REST_WINDOW_S,
    tolerance: float = REST_TOLERANCE_RAD,
    limit: float = REST_LIMIT_S,
) -> float:
    """Let ``world`` come to rest as it is, then start its clock at 0.

    Steps the world until no movable joint has moved through a range of more than ``tolerance``
    (rad or m) in the last ``window`` seconds, or for at most ``limit`` seconds; a world still
    moving then is logged as a warning naming the joint that moved most. Returns the simulated
    seconds stepped. Not paced to the wall clock.
    """
    steps_per_window = max(1, round(window / world.time_step))
    most = max(steps_per_window, round(limit / world.time_step))
    history: deque[list[float]] = deque(maxlen=steps_per_window + 1)
    history.append(world.movable_joint_angles())
    taken = 0
    while taken < most:
        world.step_unpaced(1)
        taken += 1
        history.append(world.movable_joint_angles())
        ends_agree = len(history) == history.maxlen and all(
            abs(b - a) <= tolerance for a, b in zip(history[0], history[-1], strict=True)
        )  # then check the whole window: a swing may have come back
        if ends_agree and not np.any(np.ptp(np.array(history), axis=0) > tolerance):
            break
    else:
        moved = np.ptp(np.array(history), axis=0)
        worst = int(np.argmax(moved))
        _log.warning(
            "%s: not at rest after %.1f s of simulated time: joint %s still moved %.4f "
            "over the last %.2f s",
            world.urdf_path.name,
            taken * world.time_step,
            world.movable_joint_names()[worst],
            float(moved[worst]),
            window,
        )
    world.restart_clock()
    return taken * world.time_step
