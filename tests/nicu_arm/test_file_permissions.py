"""The files a user's commands write are theirs: the umask decides, others never write; and
loading any of them from a path someone else controls runs no code.

Kinds: calibration, weights, checkpoint, the learning records (curve CSV, run summary), the
sweep's journal and tables. (The pty's 0600 is checked in tests/hal/virtual/test_pty_server.py.)
"""

from __future__ import annotations

import os
import stat
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np
import pytest

from hal.errors import ConfigError
from nicu_arm.atomic import atomic_write_text
from nicu_arm.calibration import load_calibration, nominal_sim_calibration
from nicu_arm.cli.hyper import load_hyper
from nicu_arm.errors import UsageError
from nicu_arm.learning.babbling_run import BabblingRun
from nicu_arm.learning.kinematic_arms import UrdfArm
from nicu_arm.learning.methods import make_method
from nicu_arm.learning.model import load_model
from nicu_arm.robot_config import load_robot
from nicu_arm.sweep.space import parse_grid
from nicu_arm.sweep.study import STUDY_FILE, Setup, open_study

pytest.importorskip("optuna")


def _mode(path: Path) -> int:
    return stat.S_IMODE(path.stat().st_mode)


@pytest.fixture
def run() -> BabblingRun:
    arm = UrdfArm(load_robot("nicu"))
    babbling = BabblingRun(arm, make_method("default", arm.joint_ranges, arm.home, seed=0))
    babbling.run(60)
    return babbling


def _calibration(directory: Path, run: BabblingRun) -> list[Path]:
    path = directory / "calibration.yaml"
    nominal_sim_calibration(load_robot("nicu")).save(path)
    return [path]


def _weights(directory: Path, run: BabblingRun) -> list[Path]:
    path = directory / "weights.npz"
    run.save_model(path, robot="nicu", joint_names=["a", "b", "c", "d"])
    return [path]


def _checkpoint(directory: Path, run: BabblingRun) -> list[Path]:
    return [run.save_checkpoint(directory / "run")]


def _records(directory: Path, run: BabblingRun) -> list[Path]:
    return [run.curve.write_csv(directory / "runs" / "curve.csv")]


def _journal(directory: Path, run: BabblingRun) -> list[Path]:
    from nicu_arm.sweep import outputs

    study = open_study(directory / "study")
    setup = Setup(robot="nicu", arm="kinematic", method="thesis", samples=10, seeds=(0,))
    outputs.write_tables(study, setup, directory / "study")
    return [directory / "study" / STUDY_FILE, directory / "study" / outputs.RESULTS_FILE]


KINDS: dict[str, Callable[[Path, BabblingRun], list[Path]]] = {
    "calibration": _calibration,
    "weights": _weights,
    "checkpoint": _checkpoint,
    "records": _records,
    "journal": _journal,
}


@pytest.fixture(params=[0o022, 0o027, 0o000], ids=["umask022", "umask027", "umask000"])
def umask(request: pytest.FixtureRequest) -> Iterator[int]:
    old = os.umask(request.param)
    yield int(request.param)
    os.umask(old)


@pytest.mark.parametrize("kind", KINDS)
def test_new_files_follow_the_umask_and_are_never_world_writable(
    kind: str, umask: int, run: BabblingRun, tmp_path: Path
) -> None:
    for path in KINDS[kind](tmp_path, run):
        assert _mode(path) == 0o664 & ~umask, path
        assert not _mode(path) & stat.S_IWOTH
    if kind == "records":
        assert _mode(tmp_path / "runs") == 0o775 & ~umask


def test_a_replaced_file_keeps_its_mode_but_never_world_write(tmp_path: Path) -> None:
    path = tmp_path / "calibration.yaml"
    atomic_write_text(path, "a: 1\n")
    path.chmod(0o600)
    atomic_write_text(path, "a: 2\n")
    assert _mode(path) == 0o600 and path.read_text() == "a: 2\n"
    path.chmod(0o666)
    atomic_write_text(path, "a: 3\n")
    assert _mode(path) == 0o664


# -- loading from an untrusted path runs no code ------------------------------------------------


def _python_tag(marker: Path) -> str:
    """YAML that runs a command when loaded by an unsafe loader: it would create ``marker``."""
    return f"!!python/object/apply:os.system ['touch {marker}']\n"


def test_a_calibration_with_a_python_tag_is_refused_without_running_it(tmp_path: Path) -> None:
    path, marker = tmp_path / "calibration.yaml", tmp_path / "ran"
    path.write_text(f"joints: {_python_tag(marker)}")
    with pytest.raises(ConfigError):
        load_calibration(path)
    assert not marker.exists()


def test_hyper_parameters_with_a_python_tag_are_refused_without_running_them(
    tmp_path: Path,
) -> None:
    path, marker = tmp_path / "best.yaml", tmp_path / "ran"
    path.write_text(f"method: thesis\nhyper: {_python_tag(marker)}")
    with pytest.raises(UsageError):
        load_hyper(str(path))
    assert not marker.exists()


class _Runs:
    """Unpickling this calls os.system: the payload of a hostile .npz."""

    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self) -> tuple[object, tuple[str]]:
        return (os.system, (f"touch {self.marker}",))


@pytest.mark.parametrize("kind", ["weights", "checkpoint"])
def test_an_npz_with_a_pickled_array_is_refused_without_running_it(
    kind: str, run: BabblingRun, tmp_path: Path
) -> None:
    (good,) = KINDS[kind](tmp_path, run)
    marker = tmp_path / "ran"
    with np.load(good, allow_pickle=False) as data:
        arrays = {name: data[name] for name in data.files}
    arrays[next(iter(arrays))] = np.array([_Runs(marker)], dtype=object)
    np.savez(good, **arrays)  # np.savez pickles object arrays
    with pytest.raises(ConfigError, match="pickle"):
        if kind == "weights":
            load_model(good)
        else:
            BabblingRun.resume(good.parent, run.arm)
    assert not marker.exists()


def test_a_hostile_journal_runs_no_code(tmp_path: Path) -> None:
    """Optuna's journal is JSON lines: a pickle in it is an error, never executed."""
    import pickle

    marker = tmp_path / "ran"
    (tmp_path / STUDY_FILE).write_bytes(pickle.dumps(_Runs(marker)) + b"\n")
    with pytest.raises(Exception):  # noqa: B017 - whatever Optuna raises, no code ran
        open_study(tmp_path)
    assert not marker.exists()
    assert parse_grid("thesis", "hidden=0").points()  # the module under test still works
