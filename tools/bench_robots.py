"""Every seed robot on the simulator, as a user runs it: `babble`, then `reach --file`.

For each robot: ``nicu-arm babble --robot ROBOT --samples N --seed S`` on the default sim backend
(one run per sample count, each from scratch), then ``nicu-arm reach --file goals.csv --json``
with the weights of the largest run, closed loop (default) and ``--open-loop``, on ``--goals``
goals drawn from the learning ranges: forward kinematics of joint angles drawn uniformly inside
each learned joint's range (the other joints at home), seed ``--goal-seed``. Prints, per run,
the dense/fixed/seen mean errors (mm), the samples skipped by cause, the faults ridden through
and the wall time; per reach, how many goals were reached or refused and the error statistics
(mm) of the reached ones.

Runs the installed CLI in subprocesses with ``NICU_ARM_HOME`` set to ``--home`` (calibrations and
runs go there, not into the user's home).

    python -m tools.bench_robots --robots nicu suralp planar5 omx nicu-mx2 --samples 10000 50000
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from nicu_arm.learning.run_setup import ground_truth
from nicu_arm.robot_config import known_robots, load_robot
from tools.help_text import description

CLI = [sys.executable, "-m", "nicu_arm"]


def goals_from_ranges(robot_name: str, n: int, seed: int) -> np.ndarray:
    """``n`` hand positions (metres, base frame) of uniform joint draws in the learning ranges."""
    robot = load_robot(robot_name)
    ranges = np.array([j.limits for j in robot.learn_joints])
    rng = np.random.default_rng(seed)
    q = ranges[:, 0] + rng.uniform(0.0, 1.0, (n, len(ranges))) * (ranges[:, 1] - ranges[:, 0])
    return np.asarray(ground_truth(robot)(q))


def _run(
    args: list[str], env: dict[str, str], tree: Path | None = None
) -> tuple[subprocess.CompletedProcess[str], float]:
    start = time.perf_counter()
    done = subprocess.run(
        CLI + args, env=env, cwd=tree, capture_output=True, text=True, check=False
    )
    return done, time.perf_counter() - start


def babble(
    robot: str, samples: int, seed: int, out: Path, env: dict[str, str], tree: Path | None = None
) -> dict[str, Any]:
    """One `babble` run from scratch; its run.json figures and the wall time (s). ``tree``: a
    checkout of this repository whose code runs instead (``python -m`` puts the working
    directory first on the module path); None runs the code this process imports."""
    if out.exists():
        shutil.rmtree(out)
    done, wall = _run(
        [
            "babble",
            "--robot",
            robot,
            "--samples",
            str(samples),
            "--seed",
            str(seed),
            "--out",
            str(out),
        ],
        env,
        tree,
    )
    result: dict[str, Any] = {"exit": done.returncode, "wall_s": wall}
    if done.returncode != 0:
        result["error"] = done.stderr.strip().splitlines()[-1:] or ["(no message)"]
    run_json = out / "run.json"
    if run_json.is_file():
        run = json.loads(run_json.read_text())
        result["samples"] = run["samples"]
        result["faults"] = {k: v for k, v in run["faults"].items() if v}
        result["errors"] = {k: v["mean"] for k, v in run["last_evaluation"].items()}
    return result


def reach(
    robot: str, weights: Path, goals_file: Path, open_loop: bool, env: dict[str, str]
) -> dict[str, Any]:
    """`reach --file` with ``weights``; the summary object and the wall time (s)."""
    args = [
        "reach",
        "--file",
        str(goals_file),
        "--robot",
        robot,
        "--weights",
        str(weights),
        "--json",
    ]
    if open_loop:
        args.append("--open-loop")
    done, wall = _run(args, env)
    lines = [json.loads(line) for line in done.stdout.splitlines() if line.startswith("{")]
    summary = next((line for line in lines if line.get("summary")), {})
    moves = [line["moves"] for line in lines if "moves" in line and "summary" not in line]
    return {
        **summary,
        "exit": done.returncode,
        "wall_s": wall,
        "mean_moves": float(np.mean(moves)) if moves else None,
    }


def _format_babble(robot: str, samples: int, result: dict[str, Any]) -> str:
    errors = {
        name: result.get("errors", {}).get(name, float("nan"))
        for name in ("dense", "fixed", "seen")
    }
    skipped = {
        k[len("skipped_") :]: v
        for k, v in result.get("faults", {}).items()
        if k.startswith("skipped_")
    }
    other = {k: v for k, v in result.get("faults", {}).items() if not k.startswith("skipped_")}
    text = (
        f"{robot:8s} babble {samples:6d}: exit {result['exit']}, "
        f"{result.get('samples', 0)} samples, "
        f"dense {errors['dense']:.1f} / fixed {errors['fixed']:.1f} / seen {errors['seen']:.1f}"
        " mm, "
        f"skipped {sum(skipped.values())} {skipped or ''}, faults {other or 'none'}, "
        f"{result['wall_s']:.0f} s"
    )
    if "error" in result:
        text += f"\n    stopped: {result['error'][0]}"
    return text


def _format_reach(robot: str, mode: str, result: dict[str, Any]) -> str:
    if "goals" not in result:
        return f"{robot:8s} reach {mode}: exit {result['exit']}, no summary"
    moves = result.get("mean_moves")
    return (
        f"{robot:8s} reach {mode:6s}: {result['reached']}/{result['goals']} reached, "
        f"{result['refused']} refused; mean {result['mean_mm']:.2f}, median "
        f"{result['median_mm']:.2f}, p95 {result['p95_mm']:.2f}, max {result['max_mm']:.2f} mm"
        + (f", {moves:.1f} moves" if moves is not None else "")
        + f"; {result['wall_s']:.0f} s"
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=description(__doc__))
    parser.add_argument(
        "--robots",
        nargs="+",
        default=known_robots(),
        help="robot names (default: every shipped robot)",
    )
    parser.add_argument(
        "--samples",
        nargs="+",
        type=int,
        default=[10000],
        help="babble sample counts, one run each; reach uses the largest (default: 10000)",
    )
    parser.add_argument("--seed", type=int, default=0, help="babble's --seed (default: 0)")
    parser.add_argument(
        "--goals", type=int, default=100, help="reach goals per robot (default: 100)"
    )
    parser.add_argument(
        "--goal-seed", type=int, default=1, help="seed of the goals' joint angles (default: 1)"
    )
    parser.add_argument(
        "--home",
        type=Path,
        default=Path("/tmp/nicu-arm-bench-robots"),
        help="NICU_ARM_HOME of the runs: calibrations, runs, goal files (default: %(default)s)",
    )
    args = parser.parse_args(argv)
    env = {**os.environ, "NICU_ARM_HOME": str(args.home)}
    args.home.mkdir(parents=True, exist_ok=True)
    for robot in args.robots:
        goals_file = args.home / f"goals-{robot}.csv"
        goals = goals_from_ranges(robot, args.goals, args.goal_seed)
        goals_file.write_text("".join(f"{x:.6f},{y:.6f},{z:.6f}\n" for x, y, z in goals))
        weights = None
        for samples in args.samples:
            out = args.home / "runs" / f"{robot}-{samples}-seed{args.seed}"
            result = babble(robot, samples, args.seed, out, env)
            print(_format_babble(robot, samples, result), flush=True)
            if (out / "weights.npz").is_file():
                weights = out / "weights.npz"
        if weights is None:
            continue
        for mode, open_loop in (("closed", False), ("open", True)):
            print(
                _format_reach(robot, mode, reach(robot, weights, goals_file, open_loop, env)),
                flush=True,
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
