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

from nicu_arm.atomic import atomic_write
from nicu_arm.learning.evaluation import LearningCurve

__all__ = ["plot_fixed_errors", "plot_learning_curve", "plot_workspace"]


def plot_learning_curve(curve: LearningCurve, path: str | Path, title: str = "") -> Path:
    """Mean error (mm, log scale) against samples for every goal set in the curve."""
    fig = Figure(figsize=(7, 4.5))
    ax = fig.subplots()
    for name in sorted({p.set for p in curve.points}):
        samples, mean = curve.series(name)
        ax.plot(samples, mean, label=f"{name} set", marker=".", markersize=3)
    ax.set_xlabel("samples (movements)")
    ax.set_ylabel("mean reach error [mm]")
    ax.set_yscale("log")
    ax.grid(True, which="both", alpha=0.3)
    if curve.points:
        ax.legend()
    else:  # stopped before the first test
        ax.text(0.5, 0.5, "no test yet", ha="center", va="center", transform=ax.transAxes)
    ax.set_title(title or "learning curve")
    return _save(fig, path)


def plot_workspace(positions: np.ndarray, path: str | Path, title: str = "") -> Path:
    """Reached hand positions (N, 3) in the base frame, projected on xy, xz and yz."""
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
    fig.suptitle(title or f"explored workspace ({len(positions)} samples)")
    return _save(fig, path)


def plot_fixed_errors(
    goals: np.ndarray, errors_mm: np.ndarray, path: str | Path, threshold_mm: float = 40.0
) -> Path:
    """Fixed-set goals (N, 3) m coloured green (error ≤ threshold) or red, like thesis fig. C.1."""
    goals = np.asarray(goals, dtype=float).reshape(-1, 3)
    good = np.asarray(errors_mm) <= threshold_mm
    fig = Figure(figsize=(7, 6))
    ax = fig.add_subplot(projection="3d")
    ax.scatter(*goals[good].T, c="green", label=f"≤ {threshold_mm:g} mm ({good.sum()})")
    ax.scatter(*goals[~good].T, c="red", label=f"> {threshold_mm:g} mm ({(~good).sum()})")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.legend()
    ax.set_title("fixed test set: per-point reach error")
    return _save(fig, path)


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
