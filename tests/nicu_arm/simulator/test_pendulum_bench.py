"""The pendulum bench: one MX-64 swinging a mass, its load set by ``sim:...?load=KG@M``."""

from __future__ import annotations

import math

import pybullet as p
import pytest

from hal.errors import ConfigError
from hal.ports import parse_port
from nicu_arm.cli import EXIT_USAGE, main
from nicu_arm.simulator.hardware import open_simulator
from nicu_arm.simulator.spec import SERVOS, SimSpec
from nicu_arm.simulator.world_urdf import HandLoad, parse_hand_load

GRAVITY = 9.81


def _spec(text: str) -> SimSpec:
    return SimSpec.from_address(parse_port(text))


def test_load_option_round_trips() -> None:
    spec = _spec("sim:pendulum-mx64?load=0.3@0.2")
    assert spec.load == HandLoad(0.3, 0.2)
    assert _spec(spec.port_string()) == spec


@pytest.mark.parametrize("text", ["heavy", "0.5", "0.5@", "@0.1", "0@0.1", "0.5@-1", "1@nan"])
def test_a_load_that_is_not_kg_at_m_names_the_form(text: str) -> None:
    with pytest.raises(ConfigError, match="expected KG@M"):
        parse_hand_load(text)


def test_a_bad_load_on_the_command_line_is_a_usage_error(
    capsys: pytest.CaptureFixture[str],
) -> None:
    assert main(["scan", "--port", "sim:pendulum-mx64?load=heavy"]) == EXIT_USAGE
    assert "KG@M" in capsys.readouterr().err


def _mass_and_distance(spec: SimSpec) -> tuple[float, float]:
    with open_simulator(spec) as hardware:
        world = hardware.pybullet_world()
        info = world._info["shaft"]
        mass = p.getDynamicsInfo(world.body_id, info.index, physicsClientId=world.client_id)[0]
        centre = p.getLinkState(world.body_id, info.index, physicsClientId=world.client_id)[0]
        return mass, math.dist(centre, (0.0, 0.0, 0.0))


def test_the_bench_carries_bams_mass_and_the_option_changes_it() -> None:
    assert _mass_and_distance(_spec("sim:pendulum-mx64")) == pytest.approx((0.567, 0.105))
    assert _mass_and_distance(_spec("sim:pendulum-mx64?load=1.2@0.05")) == pytest.approx(
        (1.2, 0.05)
    )


def test_the_limp_pendulum_hangs_down() -> None:
    """0 = hanging: started there, the limp arm stays (gravity pulls along the arm)."""
    with open_simulator(_spec("sim:pendulum-mx64")) as hardware:
        hardware.bus.wait(0.5)
        world = hardware.pybullet_world()
        assert world.joint_angle("shaft") == pytest.approx(0.0, abs=1e-6)
        index = world._info["shaft"].index
        centre = p.getLinkState(world.body_id, index, physicsClientId=world.client_id)[0]
    assert centre == pytest.approx([0.0, 0.0, -0.105], abs=1e-6)


def test_an_unknown_servo_is_a_usage_error_naming_the_valid_ones(
    capsys: pytest.CaptureFixture[str],
) -> None:
    assert main(["scan", "--port", "sim:pendulum-mx64?servo=perfect"]) == EXIT_USAGE
    assert f"servo: expected one of {', '.join(SERVOS)}" in capsys.readouterr().err
