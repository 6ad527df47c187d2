"""A simulated world that is not the URDF: seeded, bounded, and scored on the truth."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from reaching import reachable_goal

from hal.errors import ConfigError
from nicu_arm.backends import open_session
from nicu_arm.cli import main
from nicu_arm.kinematics import Kinematics
from nicu_arm.robot_config import load_robot
from nicu_arm.simulator.reality_gap import RealityGap, parse_reality_gap
from nicu_arm.simulator.world_urdf import write_world_urdf


def test_the_grammar() -> None:
    assert parse_reality_gap("links=0.01,offsets=2,seed=1") == RealityGap(0.01, 2.0, 1)
    assert parse_reality_gap("offsets=0.5") == RealityGap(0.0, 0.5, 0)
    assert parse_reality_gap("backlash=0.3,seed=2") == RealityGap(seed=2, backlash_deg=0.3)
    for gap in (RealityGap(0.004, 1.5, 7), RealityGap(0.01, 2, 1, backlash_deg=0.3)):
        assert parse_reality_gap(gap.spec()) == gap
    for bad, where in [("links=-1", "links"), ("speed=2", "speed=2"), ("seed=1.5", "seed")]:
        with pytest.raises(ConfigError) as caught:
            parse_reality_gap(bad)
        assert caught.value.field == where


def _chain_lengths(path: Path, robot_name: str = "nicu") -> np.ndarray:
    robot = load_robot(robot_name)
    kinematics = Kinematics.from_robot(robot, urdf=path)
    q = np.zeros((1, kinematics.n_joints))
    return np.asarray(kinematics.forward(q))[0]


def test_links_and_offsets_move_the_hand_by_about_their_size(tmp_path: Path) -> None:
    robot = load_robot("nicu")
    nominal = _chain_lengths(robot.urdf_path)
    same = write_world_urdf(robot, RealityGap(), tmp_path / "zero")
    assert np.allclose(_chain_lengths(same), nominal, atol=1e-9)
    links = write_world_urdf(
        robot,
        RealityGap(links_m=0.01, seed=1),
        tmp_path / "links",
    )
    moved = np.linalg.norm(_chain_lengths(links) - nominal)
    assert 0.001 < moved < 0.01 * 6  # at most 0.01 m per link of the chain
    offsets = write_world_urdf(
        robot,
        RealityGap(offsets_deg=2, seed=1),
        tmp_path / "offsets",
    )
    turned = np.linalg.norm(_chain_lengths(offsets) - nominal)
    assert 0.001 < turned < np.radians(2) * 0.4 * 4  # arm ~0.4 m, four joints
    again = write_world_urdf(
        robot,
        RealityGap(offsets_deg=2, seed=1),
        tmp_path / "again",
    )
    assert again.read_text() == offsets.read_text()


def test_backlash_puts_the_true_hand_off_what_the_joints_say() -> None:
    """With play at every joint only, the servos reach their goals while the true hand rests
    on the side gravity pushes it to: off the forward kinematics by about the play's size. The
    play is the ideal motor's (the DC motor models none)."""
    robot = load_robot("nicu")
    kinematics = Kinematics.from_robot(robot)
    offsets_mm = []
    for spec in ("seed=1", "backlash=1,seed=1"):
        with open_session(robot, f"sim:nicu?servo=ideal&gap={spec}") as session:
            arm = session.arm
            arm.move(arm.with_learned(np.radians([10.0, -40.0, -30.0, -60.0])))
            joints = arm.read_joints()[arm.learned_columns]
            sensed = np.asarray(kinematics.forward(joints[None, :]))[0]
            offsets_mm.append(1000 * np.linalg.norm(session.simulator.hand_position() - sensed))
    assert offsets_mm[0] < 0.05
    # half of 1 degree at each of four joints, 0.1-0.45 m from the hand: a few millimetres
    assert 0.5 < offsets_mm[1] < 8


def test_reach_on_a_gap_reports_the_true_error_beside_the_sensed_one(
    nicu_weights: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """With the kinematic sensor the loop closes on what the URDF says; the simulator's true
    hand stays off by about the size of the gap, and reach says so."""
    goal = [str(v) for v in reachable_goal()]
    gap = ["--reality-gap", "links=0.01,offsets=2,seed=1"]
    code = main(
        [
            "reach",
            *goal,
            "--weights",
            str(nicu_weights),
            *gap,
            "--sensor",
            "kinematic",
            "--json",
            "--tolerance",
            "1",
        ]
    )
    result = json.loads(capsys.readouterr().out.splitlines()[-1])
    assert code in (0, 3)
    assert result["error_mm"] <= 1.5
    assert result["world_error_mm"] > 2 * result["error_mm"]
    code = main(["reach", *goal, "--weights", str(nicu_weights), *gap, "--json"])
    world = json.loads(capsys.readouterr().out.splitlines()[-1])
    assert world["world_error_mm"] == pytest.approx(world["error_mm"], abs=1e-3)


def test_world_sensor_needs_the_simulator(
    nicu_weights: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code = main(
        [
            "reach",
            "0.2",
            "-0.2",
            "0.0",
            "--port",
            "/dev/ttyNOPE",
            "--sensor",
            "world",
            "--weights",
            str(nicu_weights),
        ]
    )
    assert code == 2
    assert "--sensor world needs the simulator" in capsys.readouterr().err
