"""A run's plots say what they show: titled with robot, method and samples, errors on a
continuous millimetre scale with a colour bar, tick labels in one plain style."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg

from nicu_arm.learning import BabblingRun, make_method
from nicu_arm.learning.evaluation import ErrorStats, LearningCurve
from nicu_arm.learning.figures import fixed_errors_figure, learning_curve_figure
from nicu_arm.learning.kinematic_arms import UrdfArm
from nicu_arm.learning.run_setup import evaluator_for, plot_jobs
from nicu_arm.robot_config import load_robot

PLAIN_NUMBER = re.compile(r"^-?\d{1,3}(,\d{3})*(\.\d+)?$")


def test_every_plot_of_a_run_is_titled_with_robot_method_and_samples(tmp_path: Path) -> None:
    robot = load_robot("nicu")
    arm = UrdfArm(robot)
    method = make_method("motor", arm.joint_ranges, arm.home, seed=0)
    run = BabblingRun(arm, method, evaluator_for(robot, arm.joint_ranges))
    run.run(1200)
    jobs = plot_jobs(run, tmp_path, robot)
    assert sorted(Path(args[-1]).name for _, args, _ in jobs) == [
        "curve.png",
        "fixed_errors.png",
        "workspace.png",
    ]
    for name, _, keywords in jobs:
        assert keywords["title"] == "nicu, motor, 1,200 samples", name


def test_fixed_errors_are_coloured_on_a_continuous_millimetre_scale_with_a_colour_bar() -> None:
    goals = np.random.default_rng(0).normal(0.0, 0.1, (5, 3))
    errors = np.array([1.0, 2.0, 3.0, 4.0, 9.0])  # all far below the thesis' 40 mm threshold
    fig = fixed_errors_figure(goals, errors, "nicu, default, 10,000 samples")
    points, bar = fig.axes[0].collections[0], fig.axes[1]
    colours = points.to_rgba(errors)
    assert len({tuple(c) for c in colours}) == len(errors)  # every millimetre shows
    assert points.norm.vmin == 0.0 and points.norm.vmax == 9.0
    assert bar.get_ylabel() == "reach error [mm]"
    assert fig.get_suptitle().startswith("nicu, default, 10,000 samples\n")
    assert "5 goals, mean 3.8 mm" in fig.get_suptitle()


def test_the_learning_curve_labels_every_tick_in_plain_digits() -> None:
    curve = LearningCurve()
    for samples, mean in [(1000, 38.0), (4000, 12.0), (20000, 3.4), (100000, 2.1)]:
        curve.add(samples, samples // 10, "dense", _stats(mean))
    fig = learning_curve_figure(curve, "nicu, default, 100,000 samples")
    FigureCanvasAgg(fig).draw()
    ax = fig.axes[0]
    for axis in (ax.xaxis, ax.yaxis):
        major = [label.get_text() for label in axis.get_ticklabels() if label.get_text()]
        minor = [label.get_text() for label in axis.get_ticklabels(minor=True)]
        assert major and all(PLAIN_NUMBER.match(text) for text in major), major
        assert not any(minor), minor
    assert "100,000" in [label.get_text() for label in ax.xaxis.get_ticklabels()]


def _stats(mean: float) -> ErrorStats:
    return ErrorStats(mean=mean, median=mean, p95=2 * mean, max=3 * mean)
