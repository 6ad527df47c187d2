"""A sweep's heatmap.png is titled with the robot, the method and the samples of its runs."""

from __future__ import annotations

from pathlib import Path

import optuna
import pytest
from matplotlib.figure import Figure
from optuna.distributions import CategoricalDistribution
from optuna.trial import create_trial

from nicu_arm.sweep.outputs import plot_heatmap


def test_the_heatmap_title_names_robot_method_and_samples(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    study = optuna.create_study()
    space = {
        "hidden": CategoricalDistribution([0, 5]),
        "perturbation": CategoricalDistribution([0.1, 0.2]),
    }
    for (hidden, perturbation), value in zip(
        [(0, 0.1), (0, 0.2), (5, 0.1), (5, 0.2)], [40.0, 35.0, 20.0, 25.0], strict=True
    ):
        params = {"hidden": hidden, "perturbation": perturbation}
        study.add_trial(create_trial(params=params, distributions=space, value=value))
    titles: list[str] = []
    suptitle = Figure.suptitle

    def record(figure: Figure, text: str, **kwargs: object) -> object:
        titles.append(text)
        return suptitle(figure, text, **kwargs)

    monkeypatch.setattr(Figure, "suptitle", record)
    path = plot_heatmap(
        study, tmp_path / "heatmap.png", "final", "nicu, thesis, 2,000 samples a run"
    )
    assert path is not None and path.read_bytes()[:4] == b"\x89PNG"
    assert titles == [
        "nicu, thesis, 2,000 samples a run: 4 trials; best 20.0 mm at hidden 5, perturbation 0.1"
    ]
