"""The whole ``nicu-arm babble`` against the bare protocol loop, alternated, round by round.

This 2-core virtual machine's speed drifts by a third over hours, and a babble (two processes: the
arm and the update worker) drifts more than a one-process benchmark, so a babble's samples/s alone
says little about the code. Each round runs ``tools/bench_sim``'s protocol loop (a) in this process
(the simulated NICU's SYNC_WRITE and BULK_READs, no safety, no learner), then the README's main job
as a user runs it: ``python -m nicu_arm babble --samples N`` in a fresh process
(``tools/bench_robots``' runner), timed from start to exit. The ratio of the two rates is the share
of the protocol loop's speed that the whole babble keeps. The simulated arm is calibrated before
the first round (in a temporary ``NICU_ARM_HOME``), so no round includes that.

``--baseline TREE`` compares with the code of another checkout, for example the commit before a
change (``git worktree add ../before COMMIT``): each round then also runs that checkout's own
``tools/bench_sim`` (its protocol loop read off its output) and its babble, with its own
calibration, and reports how many times as fast this checkout's babble is. Both checkouts run on
this process's Python and packages. Run from the repository root:

    python -m tools.bench_babble [--rounds 5] [--samples 10000] [--loop-samples 2000]
                                 [--baseline TREE]
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from tools.bench_robots import babble
from tools.bench_sim import (
    DEFAULT_POLL_MS,
    DEFAULT_STEP_DEG,
    DEFAULT_TORQUE_LIMIT,
    bench_protocol_loop,
    load_nicu,
)
from tools.help_text import description

LOOP_LINE = re.compile(r"\(a\) protocol loop:\s+(\d+) samples/s")


def _timed_babble(
    samples: int, home: Path, out: Path, tree: Path | None = None
) -> tuple[float, dict[str, float]]:
    """Wall-clock seconds of one ``nicu-arm babble`` of ``samples`` samples on the simulated NICU
    (its data under ``home``, its run in ``out``; the code of checkout ``tree``, or this one), and
    its final mean test errors in mm."""
    env = {**os.environ, "NICU_ARM_HOME": str(home)}
    result = babble("nicu", samples, 0, out, env, tree)
    if result["exit"] != 0:
        raise RuntimeError(f"nicu-arm babble in {tree or 'this checkout'}: {result['error'][0]}")
    return result["wall_s"], result["errors"]


def _baseline_loop(tree: Path, samples: int) -> float:
    """Samples/s of the protocol loop (a) of checkout ``tree``'s own ``tools.bench_sim``, run
    there in a fresh process (it runs its other loops too; only (a) is read)."""
    done = subprocess.run(
        [sys.executable, "-m", "tools.bench_sim", "--samples", str(samples)],
        cwd=tree,
        capture_output=True,
        text=True,
        check=False,
    )
    match = LOOP_LINE.search(done.stdout)
    if done.returncode != 0 or match is None:
        last = (done.stderr.strip().splitlines() or ["no protocol loop line"])[-1]
        raise RuntimeError(f"tools.bench_sim in {tree}: {last}")
    return float(match.group(1))


class Series:
    """One checkout's rounds: protocol loop rates, babble rates (samples/s)."""

    def __init__(self, name: str) -> None:
        self.name = name
        self.loops: list[float] = []
        self.babbles: list[float] = []

    def add(self, loop: float, samples: int, seconds: float, errors: dict[str, float]) -> str:
        """Record a round; its report."""
        rate = samples / seconds
        self.loops.append(loop)
        self.babbles.append(rate)
        shown = ", ".join(f"{name} {mm:.1f}" for name, mm in errors.items())
        return (
            f"{self.name}: protocol loop {loop:.0f} samples/s; babble {seconds:.2f} s = "
            f"{rate:.0f} samples/s ({shown} mm); ratio {rate / loop:.3f}"
        )

    def summary(self) -> str:
        ratios = [b / a for a, b in zip(self.loops, self.babbles, strict=True)]
        return (
            f"{self.name}, medians of {len(ratios)}: protocol loop "
            f"{statistics.median(self.loops):.0f} samples/s, babble "
            f"{statistics.median(self.babbles):.0f} samples/s, ratio "
            f"{statistics.median(ratios):.3f} (range {min(ratios):.3f}-{max(ratios):.3f})"
        )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=description(__doc__))
    parser.add_argument("--rounds", type=int, default=5, help="protocol loop + babble pairs")
    parser.add_argument("--samples", type=int, default=10_000, help="samples per babble")
    parser.add_argument(
        "--loop-samples", type=int, default=2000, help="samples of the protocol loop per round"
    )
    parser.add_argument(
        "--baseline",
        type=Path,
        metavar="TREE",
        help="another checkout of this repository (git worktree add TREE COMMIT): each round "
        "also runs its own protocol loop and babble, and reports this checkout's speed-up",
    )
    args = parser.parse_args(argv)
    specs = load_nicu()
    present = Series("this checkout")
    baseline = Series(f"baseline {args.baseline}")
    speedups: list[float] = []
    with tempfile.TemporaryDirectory() as scratch:
        home, baseline_home = Path(scratch) / "home", Path(scratch) / "baseline-home"
        _timed_babble(2, home, Path(scratch) / "calibrating")  # calibrates the simulated arm
        if args.baseline is not None:
            _timed_babble(2, baseline_home, Path(scratch) / "calibrating", args.baseline)
        for number in range(1, args.rounds + 1):
            loop, _ = bench_protocol_loop(
                specs, args.loop_samples, DEFAULT_STEP_DEG, DEFAULT_TORQUE_LIMIT, DEFAULT_POLL_MS
            )
            seconds, errors = _timed_babble(args.samples, home, Path(scratch) / "run")
            print(
                f"round {number}: " + present.add(loop, args.samples, seconds, errors), flush=True
            )
            if args.baseline is not None:
                loop = _baseline_loop(args.baseline, args.loop_samples)
                before, errors = _timed_babble(
                    args.samples, baseline_home, Path(scratch) / "run", args.baseline
                )
                speedups.append(before / seconds)
                print(
                    f"round {number}: "
                    + baseline.add(loop, args.samples, before, errors)
                    + f"; this checkout's babble {before / seconds:.2f}x as fast",
                    flush=True,
                )
    print(present.summary())
    if args.baseline is not None:
        print(baseline.summary())
        print(
            f"this checkout's babble {statistics.median(speedups):.2f}x as fast as the "
            f"baseline's (median; range {min(speedups):.2f}-{max(speedups):.2f})"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
