"""Reproduce the seed thesis' experiments and write ``DIR/report.md`` with its pictures.

Usage::

    python -m tools.reproduce_thesis --out DIR [--quick] [--workers 2] [--seed 0] [--report-only]
        [--dask-scheduler tls://HOST:PORT --tls-ca-file CA --tls-cert CERT --tls-key KEY]

``--workers N`` local processes run the experiments, or the workers of a running Dask
scheduler (as for ``nicu-arm sweep --dask-scheduler``; the scheduler and its workers also need
this repository's ``tools`` package importable, e.g. started with ``PYTHONPATH`` at it).

Runs, on the robots' URDF kinematics (``nicu_arm.learning.kinematic_arms.UrdfArm``):

* the appendix C grid: every learning-rate/perturbation pair of tables C.1–C.21 with its node
  counts, method ``thesis``, 50,000 iterations (``--quick``: 5,000), the thesis' measure (mean
  and standard deviation of the fixed-set error over the tests after the first fifth, a test
  every 1/25 of the budget); as a sweep study in ``DIR/appendix_c`` (resumable);
* tables 4.1 and 4.2 (the best cells), figures 4.2, 4.3 and 4.5 as heat maps;
* figure 4.6: fixed- and seen-set error over lines for LR 0.717, E 0.233, 10 nodes, 100,000
  lines (``--quick``: 10,000), and the single-layer perceptron (0 nodes) alike;
* SURALP (chapter 5): 2 hidden layers × 40, LR 0.7, E 0.233;
* the planar arm (appendix A): the thesis' learner (2 × 100 hidden) against ``rolf``;

each beside the project's ``default`` method at the same number of samples, with the samples
and the wall time it took. Errors are mm; the thesis' values are converted from its metres.
"""

from __future__ import annotations

import argparse
import sys
import time
from concurrent.futures import Future
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import optuna
from optuna.trial import TrialState

from nicu_arm.atomic import atomic_write_text
from nicu_arm.cli.sweep import add_tls_arguments, scheduler_engine
from nicu_arm.learning.kinematic_arms import UrdfArm
from nicu_arm.learning.run_setup import evaluator_for
from nicu_arm.robot_config import load_robot
from nicu_arm.sweep.engines import Engine, local
from nicu_arm.sweep.security import INSECURE_WARNING
from nicu_arm.sweep.space import check_points
from nicu_arm.sweep.study import ProgressFn, Setup, SweepSummary, TrialRecord, open_study, run_sweep
from nicu_arm.sweep.trial import Job
from tools import thesis_figures
from tools.help_text import description
from tools.thesis_data import BEST_4_1_4_2, SUMMARY, TABLES
from tools.thesis_runs import Curve, LineJob, run_lines, run_samples


@dataclass(frozen=True)
class Budgets:
    """Samples (or lines) per experiment."""

    grid: int  # iterations per appendix C cell
    lines: int  # figure 4.6 and the single-layer perceptron
    suralp: int
    planar: int


BUDGETS = {
    False: Budgets(grid=50000, lines=100000, suralp=100000, planar=100000),
    True: Budgets(grid=2000, lines=5000, suralp=20000, planar=20000),
}
THESIS_HYPER = {"learning_rate": 0.717, "perturbation": 0.233, "hidden": [10]}
SURALP_HYPER = {"learning_rate": 0.7, "perturbation": 0.233, "hidden": [40, 40]}
PLANAR_HYPER = {"hidden": [100, 100]}


def grid_points() -> list[dict[str, Any]]:
    """Every cell of tables C.1–C.21 as sweep parameters, the smaller (cheaper) networks first,
    so that a run stopped early has every table's small and mid-sized networks."""
    cells = [
        {"hidden": n, "learning_rate": lr, "perturbation": e}
        for _, rows in TABLES.values()
        for n, lr, e, _, _ in rows
    ]
    return sorted(cells, key=lambda cell: cell["hidden"])


def grid_setup(quick: bool, seeds: tuple[int, ...]) -> Setup:
    """The appendix C study: thesis method on NICU's kinematics, the thesis' measure."""
    samples = BUDGETS[quick].grid
    return Setup("nicu", "kinematic", "thesis", samples, seeds, "mean-over-tests", samples // 25)


def run_grid(
    out: Path, quick: bool, seeds: tuple[int, ...], engine: Engine, progress: ProgressFn | None
) -> SweepSummary:
    """Run (or continue) the appendix C study in ``out/appendix_c``."""
    space = check_points("thesis", grid_points())
    return run_sweep(out / "appendix_c", grid_setup(quick, seeds), space, engine, progress=progress)


def grid_results(out: Path) -> dict[tuple[int, float, float], TrialRecord]:
    """The complete cells of the study in ``out/appendix_c`` by (hidden, LR, E)."""
    study = open_study(out / "appendix_c")
    cells = {}
    for trial in study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)):
        p = trial.params
        record = TrialRecord(
            trial.number, dict(p), float(trial.value or 0.0), trial.user_attrs["results"]
        )
        cells[(int(p["hidden"]), float(p["learning_rate"]), float(p["perturbation"]))] = record
    return cells


def single_runs(b: Budgets, seed: int) -> dict[str, tuple[Any, Any]]:
    """The report's single runs: name → (function, job) for the engine."""
    every = max(1, b.grid // 25)
    return {
        "default@grid": (run_samples, Job("nicu", "kinematic", "default", {}, seed, b.grid, every)),
        "fig4.6": (run_lines, LineJob("nicu", "thesis", THESIS_HYPER, seed, b.lines)),
        "slp": (
            run_lines,
            LineJob("nicu", "thesis", {**THESIS_HYPER, "hidden": []}, seed, b.lines),
        ),
        "fig4.6 default": (
            run_samples,
            Job("nicu", "kinematic", "default", {}, seed, 2 * b.lines, max(1, b.lines // 25)),
        ),
        "suralp thesis": (
            run_samples,
            Job("suralp", "kinematic", "thesis", SURALP_HYPER, seed, b.suralp, b.suralp // 50),
        ),
        "suralp default": (
            run_samples,
            Job("suralp", "kinematic", "default", {}, seed, b.suralp, b.suralp // 50),
        ),
        "planar thesis": (
            run_samples,
            Job("planar5", "kinematic", "thesis", PLANAR_HYPER, seed, b.planar, b.planar // 50),
        ),
        "planar rolf": (
            run_samples,
            Job("planar5", "kinematic", "rolf", {}, seed, b.planar, b.planar // 50),
        ),
        "planar default": (
            run_samples,
            Job("planar5", "kinematic", "default", {}, seed, b.planar, b.planar // 50),
        ),
    }


def _mm(metres: float) -> str:
    return f"{1000.0 * metres:.1f}"


def _fixed_points(robot: str) -> int:
    config = load_robot(robot)
    return len(evaluator_for(config, UrdfArm(config).joint_ranges).sets["fixed"])


def _at_lines(curve: Curve, lines: int, column: int) -> float:
    rows = [r for r in curve.rows if r[1] >= lines] or curve.rows[-1:]
    return float(rows[0][column])


def _grid_sections(
    cells: dict[tuple[int, float, float], TrialRecord], default: Curve | None, b: Budgets
) -> list[str]:
    """Tables 4.1 and 4.2: the best cell of each table, thesis and ours."""
    reference = ""
    if default is not None:
        mean = float(np.mean([r[2] for r in default.rows if r[0] >= 0.2 * b.grid]))
        reference = (
            f" The project's `default` method (its own hyper-parameters) at the same budget: "
            f"{mean:.1f} mm mean over tests, {default.last(2):.1f} mm at the end "
            f"({default.wall_s:.0f} s)."
        )
    lines = [
        "## Tables 4.1 and 4.2: the best cell of each appendix C table",
        "",
        f"Mean over the tests of the fixed-set error (mm), {b.grid:,} iterations, one seed."
        + reference,
        "",
        "| table | LR | E | thesis best: nodes, mean ± std | ours best: nodes, mean ± std "
        "| ours at the thesis' best nodes | cells run | thesis 4.1/4.2 |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name, (_, rows) in TABLES.items():
        pairs = sorted({(lr, e) for _, lr, e, _, _ in rows})
        for lr, e in pairs:
            sub = [r for r in rows if (r[1], r[2]) == (lr, e)]
            best = min(sub, key=lambda r: r[3])
            ours = [(n, cells[(n, lr, e)]) for n, *_ in sub if (n, lr, e) in cells]
            if ours:
                n_best, rec = min(ours, key=lambda x: x[1].value)
                std = rec.results[0]["std_over_tests_mm"]
                mine = f"{n_best}: {rec.value:.1f} ± {std:.1f}"
                at = cells.get((best[0], lr, e))
                at_text = f"{at.value:.1f}" if at else "—"
            else:
                mine, at_text = "not run", "—"
            in_4x = ", ".join(f"{n}: {_mm(m)}" for n, m in BEST_4_1_4_2.get((lr, e), []))
            lines.append(
                f"| {name} | {lr} | {e} | {best[0]}: {_mm(best[3])} ± {_mm(best[4])} | "
                f"{mine} | {at_text} | {len(ours)}/{len(sub)} | {in_4x or ''} |"
            )
    return lines


def _appendix(cells: dict[tuple[int, float, float], TrialRecord]) -> list[str]:
    out = [
        "## Appendix C, every cell",
        "",
        "Thesis: mean ± standard deviation over the test cycles (V-REP, NICU, 50,000 "
        "iterations). Ours: the same measure, the final fixed-set error, the samples and "
        "the wall time of the run (one seed; errors mm).",
        "",
    ]
    for name, (caption, rows) in TABLES.items():
        out += [
            f"### Table {name}: {caption}",
            "",
            "| nodes | LR | E | thesis | ours (thesis method) | ours final | samples | wall s |",
            "|---|---|---|---|---|---|---|---|",
        ]
        for n, lr, e, mean, std in rows:
            rec = cells.get((n, lr, e))
            if rec is None:
                out.append(f"| {n} | {lr} | {e} | {_mm(mean)} ± {_mm(std)} | not run | | | |")
                continue
            r = rec.results[0]
            out.append(
                f"| {n} | {lr} | {e} | {_mm(mean)} ± {_mm(std)} | "
                f"{rec.value:.1f} ± {r['std_over_tests_mm']:.1f} | {r['final_mm']:.1f} | "
                f"{r['samples']:,} | {r['wall_s']:.0f} |"
            )
        out.append("")
    return out


def _single_sections(out: Path, b: Budgets, runs: dict[str, Curve]) -> list[str]:
    """Figure 4.6, the single-layer perceptron, SURALP and the planar arm: pictures and rows."""
    fig46 = runs["fig4.6"]
    thesis_figures.figure_4_6(
        fig46,
        {
            "thesis, fixed set (100,000 lines)": 1000 * SUMMARY["nicu_fixed_100k_lines"],
            "thesis, seen set": 1000 * SUMMARY["nicu_seen_100k_lines"],
        },
        out / "figure_4_6.png",
        f"figure 4.6: LR 0.717, E 0.233, 10 nodes, {b.lines:,} lines",
    )
    thesis_figures.curves_over_samples(
        {
            "thesis method, 10 nodes": fig46,
            "single-layer perceptron": runs["slp"],
            "default": runs["fig4.6 default"],
        },
        out / "mlp_slp_default.png",
        "NICU: fixed-set error over samples",
    )
    thesis_figures.curves_over_samples(
        {"thesis method, 2 x 40": runs["suralp thesis"], "default": runs["suralp default"]},
        out / "suralp.png",
        "SURALP: fixed-set error over samples",
    )
    thesis_figures.curves_over_samples(
        {
            "thesis method, 2 x 100": runs["planar thesis"],
            "rolf": runs["planar rolf"],
            "default": runs["planar default"],
        },
        out / "planar.png",
        "planar 5-DOF arm: fixed-set error over samples",
    )
    slp = runs["slp"]
    lines = [
        "",
        "## Figure 4.6 and the single-layer perceptron (NICU, LR 0.717, E 0.233)",
        "",
        "![figure 4.6](figure_4_6.png)",
        "",
        "![MLP, SLP, default](mlp_slp_default.png)",
        "",
        "| run | thesis | ours: fixed / seen at the end | lines | samples | wall s |",
        "|---|---|---|---|---|---|",
        f"| 10 hidden nodes | fixed {_mm(SUMMARY['nicu_fixed_100k_lines'])}, seen "
        f"{_mm(SUMMARY['nicu_seen_100k_lines'])} after 100,000 lines | "
        f"{fig46.last(2):.1f} / {fig46.last(3):.1f} | {fig46.lines:,} | {fig46.samples:,} | "
        f"{fig46.wall_s:.0f} |",
        f"| 0 hidden (single-layer perceptron) | ~{_mm(SUMMARY['slp_plateau'])} from ~4,000 "
        f"lines | {slp.last(2):.1f} / {slp.last(3):.1f} (fixed at 4,000 lines: "
        f"{_at_lines(slp, 4000, 2):.1f}) | {slp.lines:,} | {slp.samples:,} | {slp.wall_s:.0f} |",
        f"| default (own hyper-parameters) | — | {runs['fig4.6 default'].last(2):.1f} / "
        f"{runs['fig4.6 default'].last(3):.1f} | — | {runs['fig4.6 default'].samples:,} | "
        f"{runs['fig4.6 default'].wall_s:.0f} |",
        "",
        "## SURALP (chapter 5): 2 hidden layers x 40, LR 0.7, E 0.233",
        "",
        "![SURALP](suralp.png)",
        "",
        "| run | thesis | ours: fixed / seen / dense at the end | samples | wall s |",
        "|---|---|---|---|---|",
    ]
    for name, thesis in (
        (
            "suralp thesis",
            f"fixed {_mm(SUMMARY['suralp_fixed'])}, seen "
            f"{_mm(SUMMARY['suralp_seen'])} after 2,839 tests (~10^6 samples)",
        ),
        ("suralp default", "—"),
    ):
        c = runs[name]
        lines.append(
            f"| {name} | {thesis} | {c.last(2):.1f} / {c.last(3):.1f} / "
            f"{c.last(4):.1f} | {c.samples:,} | {c.wall_s:.0f} |"
        )
    lines += [
        "",
        "## The planar arm against Rolf (appendix A)",
        "",
        "Five joints, 1 m, in a plane. The thesis' learner with 2 x 100 hidden nodes settled "
        "after 250,000-300,000 samples; Rolf [2013] reports ~10^6. Here: `thesis` (2 x 100, LR "
        "0.717, E 0.233), `rolf` (direction sampling, return home, w_dir w_eff) and `default`.",
        "",
        "![planar](planar.png)",
        "",
        "| method | fixed / seen / dense at the end | samples | wall s |",
        "|---|---|---|---|",
    ]
    for name in ("planar thesis", "planar rolf", "planar default"):
        c = runs[name]
        lines.append(
            f"| {name} | {c.last(2):.1f} / {c.last(3):.1f} / {c.last(4):.1f} | "
            f"{c.samples:,} | {c.wall_s:.0f} |"
        )
    return lines


def write_report(
    out: Path,
    quick: bool,
    b: Budgets,
    runs: dict[str, Curve],
    cells: dict[tuple[int, float, float], TrialRecord],
    walls: dict[str, float],
    where: str,
    grid_note: str,
) -> Path:
    """``out/report.md`` and its pictures from the runs."""
    ours = {k: v.value for k, v in cells.items()}
    c1_8 = [f"C.{i}" for i in range(1, 9)]
    c9_20 = [f"C.{i}" for i in range(9, 21)]
    thesis_figures.table_heatmap(
        c1_8, ours, out / "figure_4_2.png", "figure 4.2: tables C.1-C.8, mean over tests (mm)"
    )
    thesis_figures.table_heatmap(
        c9_20, ours, out / "figure_4_3.png", "figure 4.3: tables C.9-C.20, mean over tests (mm)"
    )
    thesis_figures.pair_heatmap(
        ours, out / "figure_4_5.png", "figure 4.5: table C.21, mean over tests (mm)"
    )
    total = sum(walls.values())
    if not runs:
        head = (
            f"**Report from the appendix C study as it stands** (`--report-only`, "
            f"{b.grid:,} iterations per cell): {len(cells)} of {len(grid_points())} cells "
            "complete; figure 4.6, the single-layer perceptron, SURALP and the planar arm were "
            "not run."
        )
    elif quick:
        head = (
            f"**Quick run**: smaller budgets than the thesis' (appendix C cells {b.grid:,} "
            f"iterations instead of 50,000; {b.lines:,} lines instead of 100,000; SURALP "
            f"{b.suralp:,} and planar {b.planar:,} samples). Wall time {total:.0f} s on "
            f"{where}. The figures show the method's trends, not the "
            "thesis' budgets."
        )
    else:
        head = (
            f"**Full run**: wall time {total:.0f} s on {where} "
            f"(the single runs {walls['runs']:.0f} s)."
        )
    if grid_note:
        head += f" Appendix C: {grid_note}."
    if cells:
        cell_s = sum(float(r.results[0]["wall_s"]) for r in cells.values())
        head += f" The {len(cells)} cells' own runs took {cell_s:,.0f} s in all (one worker each)."
    lines = [
        "# The seed thesis, reproduced",
        "",
        head,
        "",
        f"Arm: the robots' URDF forward kinematics (`nicu_arm.learning.kinematic_arms.UrdfArm`), "
        f"not V-REP. Test sets: the NICU fixed set has {_fixed_points('nicu')} points at least "
        f"10 cm apart (the thesis had 110), SURALP's {_fixed_points('suralp')} at least 16 cm "
        "(the thesis had 60); seen sets 110 reached positions, redrawn at each test. Errors are "
        "mm, the distance between a goal and where the network's joints put the hand. "
        "'Mean over tests' is the thesis' measure: the mean of the fixed-set error over the "
        f"tests after the first fifth of the run, a test every {max(1, b.grid // 25):,} "
        "iterations. Thesis values are converted from its metres.",
        "",
        "![figure 4.2](figure_4_2.png)",
        "",
        "![figure 4.3](figure_4_3.png)",
        "",
        "![figure 4.5](figure_4_5.png)",
        "",
    ]
    lines += _grid_sections(cells, runs.get("default@grid"), b)
    if runs:
        lines += _single_sections(out, b, runs)
    lines += ["", *_appendix(cells)]
    path = out / "report.md"
    atomic_write_text(path, "\n".join(lines) + "\n")
    return path


def main(argv: list[str] | None = None) -> int:
    """Run every experiment (the grid resumes from ``DIR/appendix_c``) and write the report."""
    parser = argparse.ArgumentParser(description=description(__doc__))
    parser.add_argument(
        "--out",
        type=Path,
        required=True,
        metavar="DIR",
        help="directory of the report (DIR/report.md, its pictures) and of the appendix C study "
        "(DIR/appendix_c), which a second run with the same DIR continues",
    )
    parser.add_argument("--quick", action="store_true", help="small budgets, ~10 min on 2 cores")
    parser.add_argument(
        "--workers",
        type=int,
        default=2,
        help="local worker processes that run the experiments, one run each (default: 2)",
    )
    parser.add_argument(
        "--dask-scheduler", metavar="ADDRESS", help="run on a Dask scheduler, e.g. tls://host:8786"
    )
    add_tls_arguments(parser)
    parser.add_argument(
        "--seed",
        type=int,
        default=0,
        help="seed of every run: the networks' initial weights and the exploration (default: 0)",
    )
    parser.add_argument(
        "--report-only",
        action="store_true",
        help="run nothing: the report of the appendix C study in DIR as it stands",
    )
    args = parser.parse_args(argv)
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    budgets = BUDGETS[args.quick]
    args.out.mkdir(parents=True, exist_ok=True)
    walls: dict[str, float] = {}
    runs: dict[str, Curve] = {}
    grid_note = ""
    where = f"{args.workers} local worker(s)"

    def progress(done: int, total: int, record: TrialRecord) -> None:
        print(f"appendix C {done}/{total}: {record.params} {record.value:.1f} mm", flush=True)

    if args.insecure:
        print(INSECURE_WARNING, file=sys.stderr)
    if not args.report_only:
        with scheduler_engine(args) if args.dask_scheduler else local(args.workers) as engine:
            where = engine.where
            start = time.perf_counter()
            summary = run_grid(args.out, args.quick, (args.seed,), engine, progress)
            walls["grid"] = time.perf_counter() - start
            grid_note = (
                f"{summary.ran} cells computed by this run in {walls['grid']:.0f} s, "
                f"{summary.already_done} taken from an earlier run of the same study"
            )
            start = time.perf_counter()
            futures: dict[str, Future[Curve]] = {
                name: engine.executor.submit(fn, job)
                for name, (fn, job) in single_runs(budgets, args.seed).items()
            }
            for name, future in futures.items():
                runs[name] = future.result()
                print(f"{name}: {runs[name].samples:,} samples, {runs[name].wall_s:.0f} s")
            walls["runs"] = time.perf_counter() - start
    path = write_report(
        args.out, args.quick, budgets, runs, grid_results(args.out), walls, where, grid_note
    )
    print(f"report: {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
