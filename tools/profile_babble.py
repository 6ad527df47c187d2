"""Where the time of a whole ``nicu-arm babble`` goes: wall-clock timers around its parts.

Runs ``nicu-arm babble`` in this process with the given arguments (default: the README's
10,000-sample run on the simulated NICU, its output in a temporary directory) and times, in
seconds of wall-clock time, the babbling loop (``BabblingRun.run_to``) and inside it
``Arm.move`` (with its state polls, ``Arm._read_state``, and goal writes, ``Arm._send_goal``),
the method's learning from each sample in this process (``PathBabbling._learn``, with its waits
for the update worker), the test-set evaluations and the checkpoints; and PyBullet's steps
(``stepSimulation``: simulated motion, wherever the bus catches up). It counts the calls: the
physics steps, polls and moves. The timers themselves cost a little (about 1 µs a
call). A part the code does not have (older code had no update worker) is reported as absent.

``--tree TREE`` times the code of another checkout, for example the commit before a change
(``git worktree add ../before COMMIT``): this script runs again in a fresh process whose
``hal`` and ``nicu_arm`` come from ``TREE``. Run from the repository root:

    python -m tools.profile_babble [--tree TREE] [babble options, e.g. --samples 3000]
"""

from __future__ import annotations

import functools
import importlib
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

#: (label, module, attribute holding the function, function name).
_TIMED: list[tuple[str, str, str, str]] = [
    ("babbling loop", "nicu_arm.learning.babbling_run", "BabblingRun", "run_to"),
    ("  Arm.move", "nicu_arm.arm", "Arm", "move"),
    ("    state polls", "nicu_arm.arm", "Arm", "_read_state"),
    ("    goal writes", "nicu_arm.arm", "Arm", "_send_goal"),
    (
        "  learning from each sample",
        "nicu_arm.learning.methods.path_babbling",
        "PathBabbling",
        "_learn",
    ),
    (
        "    waiting for the update worker",
        "nicu_arm.learning.update_worker",
        "UpdateWorker",
        "wait",
    ),
    ("  test-set evaluations", "nicu_arm.learning.babbling_run", "BabblingRun", "evaluate"),
    ("  checkpoints", "nicu_arm.learning.babbling_run", "BabblingRun", "save_checkpoint"),
    ("PyBullet steps", "nicu_arm.simulator.world", "p", "stepSimulation"),
]


def _owner(module: str, attribute: str, name: str) -> Any | None:
    """The object holding function ``name``, or None if the code being timed has no such part
    (no such module, attribute or function)."""
    try:
        owner = getattr(importlib.import_module(module), attribute, None)
    except ModuleNotFoundError as error:
        if error.name is None or not (module + ".").startswith(error.name + "."):
            raise  # the module is there, but something it imports is missing
        return None
    return owner if hasattr(owner, name) else None


@contextmanager
def _timers(seconds: dict[str, float], calls: dict[str, int]) -> Iterator[set[str]]:
    """Wrap the parts of :data:`_TIMED` that the code has with timers, restore them after; yields
    the labels of the parts it does not have."""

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

    originals: list[tuple[Any, str, Any]] = []
    absent: set[str] = set()
    try:
        for label, module, attribute, name in _TIMED:
            owner = _owner(module, attribute, name)
            if owner is None:
                absent.add(label)
                continue
            function = getattr(owner, name)
            originals.append((owner, name, function))
            setattr(owner, name, timed(label, function))
        yield absent
    finally:
        for owner, name, function in originals:
            setattr(owner, name, function)


def _run_in_tree(tree: Path, argv: list[str]) -> int:
    """Run this script on checkout ``tree``'s code in a fresh process; its exit code."""
    if not (tree / "nicu_arm").is_dir():
        raise SystemExit(f"--tree {tree}: not a checkout of nicu-arm (no nicu_arm/ in it)")
    env = {**os.environ, "PYTHONPATH": str(tree.resolve())}
    return subprocess.run([sys.executable, __file__, *argv], cwd=tree, env=env).returncode


def run(argv: list[str]) -> int:
    """Babble with ``argv`` under the timers and print where the time went."""
    if "--tree" in argv:
        at = argv.index("--tree")
        if at + 1 == len(argv):
            raise SystemExit("--tree needs the path of a checkout, e.g. --tree ../before")
        return _run_in_tree(Path(argv[at + 1]), argv[:at] + argv[at + 2 :])
    from nicu_arm.cli import main

    seconds: dict[str, float] = {}
    calls: dict[str, int] = {}
    with tempfile.TemporaryDirectory() as scratch:
        if "--out" not in argv:
            argv = [*argv, "--out", f"{scratch}/run"]
        start = time.perf_counter()
        with _timers(seconds, calls) as absent:
            code = main(["babble", "--progress", "none", *argv])
        total = time.perf_counter() - start
    print(f"\nwall-clock seconds (timers included), babble {' '.join(argv)}:")
    print(f"  {'whole command':34s} {total:7.2f}")
    for label, *_ in _TIMED:
        if label in absent:
            print(f"  {label:34s}  absent in this code")
        else:
            print(f"  {label:34s} {seconds.get(label, 0.0):7.2f}   ({calls.get(label, 0):,} calls)")
    outside = total - seconds.get("babbling loop", 0.0)
    print(f"  {'before and after the loop':34s} {outside:7.2f}")
    return code


if __name__ == "__main__":
    sys.exit(run(sys.argv[1:]))
