"""Runs: evaluation cadence, checkpoint/resume identity, atomic files, model files, plots."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from matplotlib.figure import Figure

from nicu_arm.learning import figures
from nicu_arm.learning.babbling_run import CHECKPOINT_FILE, BabblingRun
from nicu_arm.learning.evaluation import Evaluator, errors_mm
from nicu_arm.learning.goal_sets import dense_set, fixed_set
from nicu_arm.learning.kinematic_arms import NicuChainArm
from nicu_arm.learning.methods import METHODS, make_method
from nicu_arm.learning.model import load_model
from nicu_arm.learning.storage import read_npz, write_npz


def _evaluator(arm: NicuChainArm) -> Evaluator:
    return Evaluator(
        arm.forward,
        dense=dense_set(arm.forward, arm.joint_ranges, 200),
        fixed=fixed_set(arm.forward, arm.joint_ranges, 0.05, 30, 2000),
    )


def _run(name: str, arm: NicuChainArm, **options: object) -> BabblingRun:
    method = make_method(name, arm.joint_ranges, arm.home, seed=3)
    return BabblingRun(arm, method, _evaluator(arm), **options)  # type: ignore[arg-type]


@pytest.mark.parametrize("name", sorted(METHODS))
def test_resume_continues_bit_for_bit(name: str, tmp_path: Path):
    straight = _run(name, NicuChainArm())
    straight.run(400)
    split = _run(name, NicuChainArm())
    split.run(200)
    split.save_checkpoint(tmp_path)
    resumed = BabblingRun.resume(tmp_path, NicuChainArm(), _evaluator(NicuChainArm()))
    resumed.run(200)
    a, b = straight.method.state(), resumed.method.state()
    assert a[0].keys() == b[0].keys()
    for k in a[0]:
        np.testing.assert_array_equal(a[0][k], b[0][k], err_msg=k)
    assert a[1] == b[1]
    assert resumed.samples == straight.samples == 400


def test_evaluation_every_200_lines_and_at_the_end():
    run = _run("thesis", NicuChainArm(), eval_every_lines=50)
    run.run(500)
    lines = [p.lines for p in run.curve.points if p.set == "dense"]
    assert lines[:-1] == list(range(50, 50 * len(lines), 50))
    assert {p.set for p in run.curve.points} == {"dense", "fixed", "seen"}
    assert run.curve.points[-1].samples == 500


def test_methods_without_lines_evaluate_every_n_samples():
    run = _run("motor", NicuChainArm(), eval_every_samples=100)
    run.run(350)
    assert [p.samples for p in run.curve.points if p.set == "dense"] == [100, 200, 300, 350]


def test_periodic_checkpoints_and_progress(tmp_path: Path):
    seen = []
    run = _run("thesis", NicuChainArm(), checkpoint_dir=tmp_path, checkpoint_every_lines=20)
    run.run(300, seen.append)
    assert (tmp_path / CHECKPOINT_FILE).exists() and (tmp_path / "checkpoint.json").exists()
    assert [p.samples for p in seen[:3]] == [1, 2, 3] and seen[-1].evaluation is not None
    assert 0 < read_npz(tmp_path / CHECKPOINT_FILE)[1]["samples"] <= 300


def test_atomic_write_leaves_old_or_new_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    path = tmp_path / "state.npz"
    write_npz(path, {"a": np.arange(3)}, {"v": 1})

    def broken_fsync(fd: int) -> None:
        raise OSError("disk gone")

    monkeypatch.setattr(os, "fsync", broken_fsync)
    with pytest.raises(OSError):
        write_npz(path, {"a": np.arange(5)}, {"v": 2})
    monkeypatch.undo()
    arrays, meta = read_npz(path)
    assert meta == {"v": 1} and list(arrays["a"]) == [0, 1, 2]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["state.npz"]
    write_npz(path, {"a": np.arange(5)}, {"v": 2})
    assert read_npz(path)[1] == {"v": 2}


def test_model_file_loads_without_pickle_and_predicts_the_same(tmp_path: Path):
    arm = NicuChainArm()
    run = _run("default", arm)
    run.run(300)
    path = run.save_model(
        tmp_path / "model.npz",
        robot="nicu-test",
        joint_names=["yaw", "pitch", "roll", "elbow"],
        calibration={"offsets": [0, 0, 0, 0]},
    )
    with np.load(path, allow_pickle=False) as data:
        assert all(data[k].dtype != object for k in data.files)
    model = load_model(path)
    goals = dense_set(arm.forward, arm.joint_ranges, 50)
    np.testing.assert_array_equal(model.predict(goals), run.method.predict(goals))
    assert model.joint_names == ["yaw", "pitch", "roll", "elbow"]
    assert model.meta["calibration"] == {"offsets": [0, 0, 0, 0]}
    assert model.meta["samples"] == 300 and "dense" in model.meta["metrics"]
    q = model.predict(goals[0])
    assert q.shape == (4,) and np.all(q >= arm.joint_ranges[:, 0])


def test_plots_and_csv_are_written(tmp_path: Path):
    arm = NicuChainArm()
    run = _run("thesis", arm, eval_every_lines=20)
    run.run(300)
    fixed = run.evaluator.sets["fixed"]  # type: ignore[union-attr]
    errors = errors_mm(run.method.predict, arm.forward, fixed)
    outputs = [
        figures.plot_learning_curve(run.curve, tmp_path / "curve.png", "test"),
        figures.plot_workspace(
            run.reached.positions[: run.reached.size], tmp_path / "ws.png", "test"
        ),
        figures.plot_fixed_errors(fixed, errors, tmp_path / "fixed.png", "test"),
    ]
    for path in outputs:
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    csv = run.curve.write_csv(tmp_path / "curve.csv").read_text().splitlines()
    assert csv[0] == "samples,lines,set,mean,median,p95,max" and len(csv) > 3


def test_each_plot_is_drawn_once(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The layout is made once (tight_layout) and saving draws the figure once: no second draw
    to lay it out again."""
    draws: list[str] = []
    draw = Figure.draw

    def counted(figure: Figure, renderer: object) -> None:
        draws.append(figure.get_suptitle() or figure.axes[0].get_title())
        draw(figure, renderer)

    monkeypatch.setattr(Figure, "draw", counted)
    positions = np.random.default_rng(0).normal(0.0, 0.1, (500, 3))
    figures.plot_workspace(positions, tmp_path / "ws.png", title="workspace")
    figures.plot_fixed_errors(positions[:20], np.arange(20.0) * 5, tmp_path / "fixed.png", "errors")
    assert [title.split(":")[0].split("\n")[0] for title in draws] == ["workspace", "errors"]
