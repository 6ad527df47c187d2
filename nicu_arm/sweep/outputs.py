"""A sweep's files: ``results.csv``, ``best.yaml`` and ``heatmap.png``, written atomically.

* ``results.csv``: one row per trial and seed — trial number, state, the trial's value (mm), the
  parameters, the seed, the three errors (``final_mm``, ``mean_over_tests_mm`` with
  ``std_over_tests_mm``, ``dense_mm``) and the last seen-set error (mm), samples, lines, wall
  time (s) and training samples per second.
* ``best.yaml``: the best complete trial — method, robot, arm, objective, value, budget, seeds,
  the parameters as written in the space and ``hyper``, the method's hyper-parameters, which
  ``nicu-arm babble --hyper best.yaml`` takes.
* ``heatmap.png``: the value over two parameters at a time, the others at the best trial's
  values (grid studies: one cell per grid point, like the thesis' figures 4.2–4.5; range
  searches: every trial as a point).
"""

from __future__ import annotations

import csv
import io
import itertools
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import yaml
from optuna.distributions import CategoricalDistribution, FloatDistribution, IntDistribution
from optuna.trial import FrozenTrial, TrialState

from nicu_arm.atomic import atomic_write, atomic_write_text
from nicu_arm.sweep.space import to_hyper
from nicu_arm.sweep.study_setup import Setup

if TYPE_CHECKING:
    import optuna

__all__ = ["BEST_FILE", "HEATMAP_FILE", "RESULTS_FILE", "plot_heatmap", "write_tables"]

RESULTS_FILE = "results.csv"
BEST_FILE = "best.yaml"
HEATMAP_FILE = "heatmap.png"
MEASURES = (
    "final_mm",
    "mean_over_tests_mm",
    "std_over_tests_mm",
    "dense_mm",
    "seen_mm",
    "samples",
    "lines",
    "wall_s",
    "samples_per_s",
)


def _complete(study: optuna.Study) -> list[FrozenTrial]:
    return [t for t in study.trials if t.state == TrialState.COMPLETE]


def order(value: Any) -> tuple[int, float, str]:
    """Sort key for parameter values: numbers by size, layer sizes ``AxB`` by their nodes."""
    try:
        return (0, float(value), "")
    except (TypeError, ValueError):
        text = str(value)
        if all(part.isdigit() for part in text.split("x")):
            return (1, float(sum(int(p) for p in text.split("x"))), text)
        return (2, 0.0, text)


def write_tables(study: optuna.Study, setup: Setup, directory: Path) -> None:
    """Rewrite ``results.csv`` and ``best.yaml`` in ``directory`` from the study."""
    trials = [t for t in study.trials if t.state in (TrialState.COMPLETE, TrialState.FAIL)]
    names = sorted({n for t in trials for n in t.params}, key=str)
    fields = ["trial", "state", "value_mm", *names, "seed", *MEASURES, "error"]
    buffer = io.StringIO(newline="")
    writer = csv.DictWriter(buffer, fieldnames=fields)
    writer.writeheader()
    for trial in trials:
        base = {
            "trial": trial.number,
            "state": trial.state.name.lower(),
            "value_mm": "" if trial.value is None else f"{trial.value:.3f}",
            **{n: trial.params.get(n, "") for n in names},
            "error": trial.user_attrs.get("error", ""),
        }
        results = trial.user_attrs.get("results") or [{}]
        for result in results:
            row = dict(base, seed=result.get("seed", ""))
            for measure in MEASURES:
                value = result.get(measure, "")
                row[measure] = f"{value:.3f}" if isinstance(value, float) else value
            writer.writerow(row)
    atomic_write_text(directory / RESULTS_FILE, buffer.getvalue())
    complete = _complete(study)
    if not complete:
        return
    best = min(complete, key=lambda t: float(t.value or 0.0))
    document = {
        "method": setup.method,
        "robot": setup.robot,
        "arm": setup.arm,
        "objective": setup.objective,
        "value_mm": round(float(best.value or 0.0), 3),
        "trial": best.number,
        "samples": setup.samples,
        "seeds": list(setup.seeds),
        "params": dict(best.params),
        "hyper": {n: to_hyper(n, v) for n, v in best.params.items()},
    }
    atomic_write_text(directory / BEST_FILE, yaml.safe_dump(document, sort_keys=False))


def _cells(ax: Any, trials: list[FrozenTrial], a: str, b: str | None, best: FrozenTrial) -> Any:
    """One grid panel: value per (a, b) cell, the other parameters at the best trial's values."""
    others = [n for n in best.params if n not in (a, b)]
    chosen = [t for t in trials if all(t.params.get(n) == best.params[n] for n in others)]
    xs = sorted({t.params[a] for t in chosen}, key=order)
    ys: list[Any] = sorted({t.params[b] for t in chosen}, key=order) if b else [None]
    grid = np.full((len(ys), len(xs)), np.nan)
    for t in chosen:
        i = ys.index(t.params[b]) if b else 0
        j = xs.index(t.params[a])
        grid[i, j] = np.nanmin([grid[i, j], float(t.value or 0.0)])
    image = ax.imshow(np.ma.masked_invalid(grid), cmap="viridis", origin="lower", aspect="auto")
    for (i, j), value in np.ndenumerate(grid):
        if np.isfinite(value):
            ax.text(j, i, f"{value:.0f}", ha="center", va="center", color="w", fontsize=7)
    ax.set_xticks(range(len(xs)), [str(x) for x in xs], rotation=45, fontsize=7)
    ax.set_yticks(range(len(ys)), [str(y) for y in ys] if b else [""], fontsize=7)
    ax.set_xlabel(a)
    ax.set_ylabel(b or "")
    fixed = ", ".join(f"{n} {best.params[n]}" for n in others)
    ax.set_title(f"others at best: {fixed}" if fixed else "", fontsize=8)
    return image


def _points(ax: Any, trials: list[FrozenTrial], a: str, b: str | None) -> Any:
    """One range-search panel: every trial at its parameters, coloured by value."""
    xs = [order(t.params[a])[1] for t in trials]
    ys = [order(t.params[b])[1] if b else 0.0 for t in trials]
    values = [float(t.value or 0.0) for t in trials]
    image = ax.scatter(xs, ys, c=values, cmap="viridis", s=28, edgecolors="k", linewidths=0.3)
    for name, axis in ((a, "x"), (b, "y")):
        dist = trials[-1].distributions.get(name) if name else None
        if isinstance(dist, FloatDistribution | IntDistribution) and dist.log:
            getattr(ax, f"set_{axis}scale")("log")
    ax.set_xlabel(a)
    ax.set_ylabel(b or "")
    return image


def plot_heatmap(study: optuna.Study, path: Path, objective: str, title: str) -> Path | None:
    """Draw ``heatmap.png`` (see the module docstring) under ``title`` (robot, method, samples);
    ``None`` if no trial is complete."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg  # ~0.3 s: only when drawing
    from matplotlib.figure import Figure

    trials = _complete(study)
    if not trials:
        return None
    names = sorted({n for t in trials for n in t.params}, key=str)
    varied = [n for n in names if len({t.params.get(n) for t in trials}) > 1] or names[:1]
    pairs: list[tuple[str, str | None]] = list(itertools.combinations(varied, 2)) or [
        (varied[0], None)
    ]
    best = min(trials, key=lambda t: float(t.value or 0.0))
    grid = all(
        isinstance(d, CategoricalDistribution) for t in trials for d in t.distributions.values()
    )
    columns = min(3, len(pairs))
    rows = math.ceil(len(pairs) / columns)
    fig = Figure(figsize=(5.0 * columns, 4.2 * rows), layout="constrained")
    FigureCanvasAgg(fig)
    for index, (a, b) in enumerate(pairs):
        ax = fig.add_subplot(rows, columns, index + 1)
        image = _cells(ax, trials, a, b, best) if grid else _points(ax, trials, a, b)
        fig.colorbar(image, ax=ax, label=f"{objective} error (mm)")
    at = ", ".join(f"{n} {v}" for n, v in best.params.items())
    fig.suptitle(
        f"{title}: {len(trials)} trials; best {float(best.value or 0.0):.1f} mm at {at}",
        fontsize=9,
    )
    atomic_write(path, lambda stream: fig.savefig(stream, format="png", dpi=100))
    return path
