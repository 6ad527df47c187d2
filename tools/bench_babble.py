"""The whole ``nicu-arm babble`` against the bare protocol loop, alternated, round by round.

This 2-core virtual machine's speed drifts by a third over hours, and a babble (two processes: the
arm and the update worker) drifts more than a one-process benchmark, so a babble's samples/s alone
says little about the code. Each round runs ``tools/bench_sim``'s protocol loop (a) in this process
(the simulated NICU's SYNC_WRITE and BULK_READs, no safety, no learner), then the README's main job
as a user runs it: ``python -m nicu_arm babble --samples N`` in a fresh process
(``tools/bench_robots``' runner), timed from start to exit. The ratio of the two rates is the share
of the protocol loop's speed that the whole babble keeps. The simulated arm is calibrated before
the first round (in a temporary ``NICU_ARM_HOME``), so no round includes that. Run from the
repository root:

    python -m tools.bench_babble [--rounds 5] [--samples 10000] [--loop-samples 2000]
"""

from __future__ import annotations

import argparse
import os
import statistics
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


def _timed_babble(samples: int, home: Path, out: Path) -> tuple[float, dict[str, float]]:
    """Wall-clock seconds of one ``nicu-arm babble`` of ``samples`` samples on the simulated NICU
    (its data under ``home``, its run in ``out``), and its final mean test errors in mm."""
    result = babble("nicu", samples, 0, out, {**os.environ, "NICU_ARM_HOME": str(home)})
    if result["exit"] != 0:
        raise RuntimeError(f"nicu-arm babble failed: {result['error'][0]}")
    return result["wall_s"], result["errors"]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--rounds", type=int, default=5, help="protocol loop + babble pairs")
    parser.add_argument("--samples", type=int, default=10_000, help="samples per babble")
    parser.add_argument(
        "--loop-samples", type=int, default=2000, help="samples of the protocol loop per round"
    )
    args = parser.parse_args(argv)
    specs = load_nicu()
    loops: list[float] = []
    babbles: list[float] = []
    with tempfile.TemporaryDirectory() as scratch:
        home = Path(scratch) / "home"
        _timed_babble(2, home, Path(scratch) / "calibrating")  # calibrates the simulated arm
        for number in range(1, args.rounds + 1):
            loop, _ = bench_protocol_loop(
                specs, args.loop_samples, DEFAULT_STEP_DEG, DEFAULT_TORQUE_LIMIT, DEFAULT_POLL_MS
            )
            seconds, errors = _timed_babble(args.samples, home, Path(scratch) / f"run{number}")
            rate = args.samples / seconds
            loops.append(loop)
            babbles.append(rate)
            shown = ", ".join(f"{name} {mm:.1f}" for name, mm in errors.items())
            print(
                f"round {number}: protocol loop {loop:.0f} samples/s; babble {seconds:.2f} s = "
                f"{rate:.0f} samples/s ({shown} mm); ratio {rate / loop:.3f}",
                flush=True,
            )
    ratios = [b / a for a, b in zip(loops, babbles, strict=True)]
    print(
        f"medians of {args.rounds}: protocol loop {statistics.median(loops):.0f} samples/s, "
        f"babble {statistics.median(babbles):.0f} samples/s, ratio {statistics.median(ratios):.3f} "
        f"(range {min(ratios):.3f}-{max(ratios):.3f})"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
