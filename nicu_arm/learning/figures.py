"""Figures of a babbling run as PNG files. Positions in metres, robot base frame.

Figures are built with :class:`matplotlib.figure.Figure` and rendered by the Agg canvas, without
pyplot, so plotting never touches a display or the global backend. Files are written
atomically (:mod:`nicu_arm.atomic`): a crash while saving leaves the old picture or the new one.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

from nicu_arm.atomic import atomic_write
from nicu_arm.learning.evaluation import LearningCurve

__all__ = [
    "fixed_errors_figure",
    "learning_curve_figure",
    "plot_fixed_errors",
    "plot_learning_curve",
    "plot_workspace",
    "workspace_figure",
]

ERROR_COLOURS = "viridis"
"""The colour map of per-point errors: continuous, dark for small errors, light for large."""


def _plain(value: float, _position: float | None = None) -> str:
    """A tick label in plain digits with thousands separators: ``3``, ``20``, ``10,000``."""
    return f"{value:,.10g}"


def learning_curve_figure(curve: LearningCurve, title: str) -> Figure:
    """Mean error (mm, log scale) against samples for every goal set in the curve, titled
    ``title: learning curve``; every tick label in plain digits (1, 2, 3, 5, 10, 20, ... mm)."""
    fig = Figure(figsize=(7, 4.5))
    ax = fig.subplots()
    for name in sorted({p.set for p in curve.points}):
        samples, mean = curve.series(name)
        ax.plot(samples, mean, label=f"{name} set", marker=".", markersize=3)
    ax.set_xlabel("samples (movements)")
    ax.set_ylabel("mean reach error [mm]")
    ax.set_yscale("log")
    ax.yaxis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 3.0, 5.0)))
    ax.yaxis.set_minor_locator(LogLocator(base=10, subs=(4.0, 6.0, 7.0, 8.0, 9.0)))
    ax.yaxis.set_major_formatter(FuncFormatter(_plain))
    ax.yaxis.set_minor_formatter(NullFormatter())
    ax.xaxis.set_major_formatter(FuncFormatter(_plain))
    ax.set_xlim(left=0)
    ax.grid(True, which="both", alpha=0.3)
    if curve.points:
        ax.legend()
    else:  # stopped before the first test
        ax.text(0.5, 0.5, "no test yet", ha="center", va="center", transform=ax.transAxes)
    ax.set_title(f"{title}: learning curve")
    return fig


def plot_learning_curve(curve: LearningCurve, path: str | Path, title: str) -> Path:
    """:func:`learning_curve_figure` saved as a PNG at ``path``."""
    return _save(learning_curve_figure(curve, title), path)


def workspace_figure(positions: np.ndarray, title: str) -> Figure:
    """Reached hand positions (N, 3) in the base frame, projected on xy, xz and yz, titled
    ``title: explored workspace``."""
    positions = np.asarray(positions, dtype=float).reshape(-1, 3)
    fig = Figure(figsize=(13, 4.5))
    axes = fig.subplots(1, 3)
    for ax, (i, j), names in zip(axes, ((0, 1), (0, 2), (1, 2)), ("xy", "xz", "yz"), strict=True):
        ax.scatter(positions[:, i], positions[:, j], s=1, alpha=0.3)
        ax.scatter([0], [0], c="red", s=20, label="base origin")
        ax.set_xlabel(f"{names[0]} [m]")
        ax.set_ylabel(f"{names[1]} [m]")
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="best")
    fig.suptitle(f"{title}: explored workspace ({len(positions):,} hand positions)")
    return fig


def plot_workspace(positions: np.ndarray, path: str | Path, title: str) -> Path:
    """:func:`workspace_figure` saved as a PNG at ``path``."""
    return _save(workspace_figure(positions, title), path)


def fixed_errors_figure(goals: np.ndarray, errors_mm: np.ndarray, title: str) -> Figure:
    """Fixed-set goals (N, 3) m, each coloured by its reach error on a continuous millimetre
    scale (:data:`ERROR_COLOURS`, from 0 to the largest error) with a colour bar, like the
    thesis' figure C.1 without its 40 mm threshold; titled ``title`` and, below, the mean."""
    goals = np.asarray(goals, dtype=float).reshape(-1, 3)
    errors_mm = np.asarray(errors_mm, dtype=float).reshape(-1)
    fig = Figure(figsize=(7.5, 6))
    ax = fig.add_subplot(projection="3d")
    top = float(errors_mm.max()) if errors_mm.size else 1.0
    points = ax.scatter(
        *goals.T, c=errors_mm, cmap=ERROR_COLOURS, vmin=0.0, vmax=top or 1.0, depthshade=False
    )
    fig.colorbar(points, ax=ax, shrink=0.7, pad=0.12, label="reach error [mm]")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    mean = f", mean {errors_mm.mean():.1f} mm" if errors_mm.size else ""
    fig.suptitle(f"{title}\nerror at each fixed-set goal ({len(goals)} goals{mean})")
    return fig


def plot_fixed_errors(
    goals: np.ndarray, errors_mm: np.ndarray, path: str | Path, title: str
) -> Path:
    """:func:`fixed_errors_figure` saved as a PNG at ``path``."""
    return _save(fixed_errors_figure(goals, errors_mm, title), path)


def _save(fig: Figure, path: str | Path) -> Path:
    path = Path(path)
    FigureCanvasAgg(fig)
    fig.tight_layout()
    # tight_layout leaves a placeholder layout engine, for which savefig lays the figure out
    # once more in a whole extra draw (a fifth of the time of a 10,000-point workspace plot);
    # the layout is done, so the figure needs no engine
    fig.set_layout_engine(None)
    atomic_write(path, lambda stream: fig.savefig(stream, format="png", dpi=110))
    return path
