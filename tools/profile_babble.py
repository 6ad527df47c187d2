"""Where the time of a whole ``nicu-arm babble`` goes: wall-clock timers around its parts.

Runs ``nicu-arm babble`` in this process with the given arguments (default: the README's
10,000-sample run on the simulated NICU, its output in a temporary directory) and times, in
seconds of wall-clock time, the babbling loop (``BabblingRun.run_to``), ``Arm.move`` and inside
it the state polls (``Arm._read_state``) and goal writes (``Arm._send_goal``), PyBullet's steps
(``stepSimulation``: simulated motion, wherever the bus catches up), and the waits for the update
worker; it counts the physics steps and polls. The timers themselves cost a little (about 1 µs a
call). Run from the repository root:

    python -m tools.profile_babble [babble options, e.g. --samples 3000 --robot suralp]
"""

from __future__ import annotations

import functools
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

import hal.virtual.physics as physics
from nicu_arm.arm import Arm
from nicu_arm.cli import main
from nicu_arm.learning.run import BabblingRun
from nicu_arm.learning.update_worker import UpdateWorker

_TIMED: list[tuple[str, Any, str]] = [
    ("babbling loop", BabblingRun, "run_to"),
    ("Arm.move", Arm, "move"),
    ("  state polls", Arm, "_read_state"),
    ("  goal writes", Arm, "_send_goal"),
    ("waiting for the update worker", UpdateWorker, "wait"),
]


@contextmanager
def _timers(seconds: dict[str, float], calls: dict[str, int]) -> Iterator[None]:
    """Wrap the parts of :data:`_TIMED` and PyBullet's step with timers, restore them after."""

    def timed(label: str, function: Callable[..., Any]) -> Callable[..., Any]:
        @functools.wraps(function)
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            start = time.perf_counter()
            try:
                return function(*args, **kwargs)
            finally:
                seconds[label] = seconds.get(label, 0.0) + time.perf_counter() - start
                calls[label] = calls.get(label, 0) + 1

        return wrapper

    originals = [(owner, name, getattr(owner, name)) for _, owner, name in _TIMED]
    step = physics.p.stepSimulation
    try:
        for (label, owner, name), (_, _, function) in zip(_TIMED, originals, strict=True):
            setattr(owner, name, timed(label, function))
        physics.p.stepSimulation = timed("PyBullet steps", step)
        yield
    finally:
        for owner, name, function in originals:
            setattr(owner, name, function)
        physics.p.stepSimulation = step


def run(argv: list[str]) -> int:
    """Babble with ``argv`` under the timers and print where the time went."""
    seconds: dict[str, float] = {}
    calls: dict[str, int] = {}
    with tempfile.TemporaryDirectory() as scratch:
        if "--out" not in argv:
            argv = [*argv, "--out", f"{scratch}/run"]
        start = time.perf_counter()
        with _timers(seconds, calls):
            code = main(["babble", "--progress", "none", *argv])
        total = time.perf_counter() - start
    print(f"\nwall-clock seconds (timers included), babble {' '.join(argv)}:")
    print(f"  {'whole command':32s} {total:7.2f}")
    for label in [entry[0] for entry in _TIMED] + ["PyBullet steps"]:
        print(f"  {label:32s} {seconds.get(label, 0.0):7.2f}   ({calls.get(label, 0):,} calls)")
    outside = total - seconds.get("babbling loop", 0.0)
    print(f"  {'before and after the loop':32s} {outside:7.2f}")
    return code


if __name__ == "__main__":
    sys.exit(run(sys.argv[1:]))
