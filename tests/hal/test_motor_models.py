"""The packaged motor models match their sources and the loader rejects malformed files."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from firmware_config import MOTORS_DIR
from hal.control_table import control_table, known_models
from hal.errors import ConfigError
from hal.motor_model import known_motor_models, load_motor_model, motor_model

RATED_VOLTS = 12.0


def test_every_control_table_model_has_a_motor() -> None:
    assert known_motor_models() == known_models()


def test_mx64_carries_bams_identified_m6_and_m4() -> None:
    model = motor_model("MX-64")
    assert model.default == "m6"
    m6 = model.parameters()
    assert (m6.kt_nm_per_a, m6.resistance_ohm, m6.armature_kg_m2) == pytest.approx(
        (1.6017, 2.3164, 0.012266), rel=1e-4
    )
    assert m6.friction.model == "m6"
    assert m6.friction.load_friction_motor == pytest.approx(0.31147, rel=1e-4)
    m4 = model.parameters("m4")
    assert m4.friction.model == "m4" and m4.friction.load_friction_stribeck > 0
    assert (model.firmware.error_gain, model.firmware.max_duty) == (0.158, 0.9625)
    assert motor_model("MX-64(2.0)") is model


def test_xl330_law_is_bams_in_protocol_1_units() -> None:
    """BAM: duty = P2 * error_ticks / (256 * 885); 1.0 units are P2 * 8 / 128."""
    law = motor_model("XL330-M288").firmware
    per_p2 = 4096 / (2 * math.pi) / (256 * 885)
    assert law.error_gain == pytest.approx(per_p2 * 128 / 8, rel=1e-4)


@pytest.mark.parametrize("model", ["MX-28", "XM430-W350", "XL430-W250"])
def test_derived_motors_run_free_at_the_rated_no_load_speed(model: str) -> None:
    """kt = V / no-load speed: at full voltage the unloaded motor runs at the table's speed."""
    motor = motor_model(model).parameters()
    no_load = control_table(model).physical.no_load_speed_rpm * 2 * math.pi / 60
    assert motor.torque(RATED_VOLTS, no_load) == pytest.approx(0.0, abs=1e-3)
    assert motor.friction.model == "m4"


def test_motor_law_torque_and_current() -> None:
    motor = motor_model("MX-64").parameters()
    kt, resistance = motor.kt_nm_per_a, motor.resistance_ohm
    assert motor.current(12.0, 0.0) == pytest.approx(12.0 / resistance)
    assert motor.torque(12.0, 0.0) == pytest.approx(kt * 12.0 / resistance)
    assert motor.torque(0.0, 1.0) == pytest.approx(-(kt**2) / resistance)  # back-EMF brakes


def test_unknown_model_and_variant_name_the_known_ones() -> None:
    with pytest.raises(KeyError, match="known: MX-28"):
        motor_model("AX-12")
    with pytest.raises(KeyError, match="known: m4, m6"):
        motor_model("MX-64").parameters("m9")


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "motor.yaml"
    path.write_text(text, encoding="utf-8")
    return path


GOOD = (MOTORS_DIR / "mx28.yaml").read_text(encoding="utf-8")


@pytest.mark.parametrize(
    ("old", "new", "field", "problem"),
    [
        ("resistance_ohm: 8.57143", "resistance_ohm: -1", "variants.m4.resistance_ohm", "> 0"),
        ("max_duty: 0.9625", "max_duty: 1.5", "firmware.max_duty", "(0, 1]"),
        ("default: m4", "default: m6", "default", "no variant 'm6'"),
        ("model: m4", "model: m1", "variants.m4.friction.friction_stribeck", "m1 has no"),
        ("alpha: 1.3344", "alpha: 0", "variants.m4.friction.alpha", "> 0"),
        ("kt_nm_per_a: 2.08348", "kt_nm_per_a: fast", "variants.m4.kt_nm_per_a", "expected"),
        ("[10.0, 14.8]", "[14.8, 10.0]", "voltage_range_v", "min <= max"),
        ("  max_duty: 0.9625", "  max_duty: 0.9625\n  punch: 3", "firmware.punch", "unknown key"),
    ],
)
def test_bad_field_is_a_config_error_naming_it(
    tmp_path: Path, old: str, new: str, field: str, problem: str
) -> None:
    assert old in GOOD
    path = _write(tmp_path, GOOD.replace(old, new, 1))
    with pytest.raises(ConfigError) as caught:
        load_motor_model(path)
    assert caught.value.field == field
    assert problem in caught.value.problem


def test_good_file_loads(tmp_path: Path) -> None:
    assert load_motor_model(_write(tmp_path, GOOD)).models == ("MX-28", "MX-28(2.0)")
