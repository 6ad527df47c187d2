"""hal.servos on both protocols: model check, registers by name, unit conversions, status,
torque; the same behaviour on Protocol 1.0 and 2.0 by register roles, then what one protocol has."""

from __future__ import annotations

import dataclasses
import math
import re

import pytest
from hypothesis import given
from hypothesis import strategies as st
from kinematic_bus import kinematic_bus
from protocols import over_protocols

from hal import control_table as control_table_module
from hal.control_table import control_table, known_models
from hal.errors import BusTimeoutError, OverheatingError, RegisterAccessError, WrongModelError
from hal.register_roles import POSITION_MODE, roles_for
from hal.servos import MX64, DynamixelServo, known_drivers, servo_driver
from hal.units import (
    decode_signed_magnitude,
    load_percent_from_register,
    rad_s_to_register,
    radians_to_ticks,
    register_to_rad_s,
    ticks_to_radians,
)

RPM_PER_UNIT = 0.114  # Protocol 1.0 speed unit
TICKS = 4096  # per revolution


@dataclasses.dataclass(frozen=True)
class Facts:
    """What the tests below use on one protocol."""

    driven: str
    """The model the motion tests drive."""
    driven_speed_tolerance: float
    """How close (rad/s) Present Speed comes to the speed cap while moving."""
    speed_capped: str
    """The model whose speed-cap limits are checked."""
    too_fast: float
    """A speed (rad/s) above that model's maximum speed cap."""
    present: tuple[str, int]
    """The model and ID of a servo that another model's driver connects to."""
    expected: str
    """The model a driver expects where ``present`` answers."""
    shutdown: str
    """The model that overheats in the shutdown test."""
    shutdown_error: str
    """The error name ``status`` reports for its overheating."""


FACTS = {
    1.0: Facts("MX-64", 0.02, "MX-28", 50.0, ("MX-64", 11), "MX-28", "MX-28", "overheating error"),
    2.0: Facts(
        "XM430-W350",
        0.03,
        "XL330-M288",
        1000.0,
        ("XL430-W250", 1),
        "XM430-W350",
        "MX-28(2.0)",
        "hardware alert (overheating error)",
    ),
}


# -- conversions (Protocol 1.0's speed unit) -------------------------------------------------


def test_tick_2048_is_pi_radians() -> None:
    assert ticks_to_radians(0, TICKS) == 0.0
    assert ticks_to_radians(2048, TICKS) == pytest.approx(math.pi)
    assert ticks_to_radians(1024, TICKS) == pytest.approx(math.pi / 2)
    assert radians_to_ticks(math.pi, TICKS) == 2048


@given(st.integers(0, 4095))
def test_ticks_round_trip_through_radians(ticks: int) -> None:
    assert radians_to_ticks(ticks_to_radians(ticks, TICKS), TICKS) == ticks


def test_speed_units_are_0_114_rpm() -> None:
    one_unit = RPM_PER_UNIT * 2 * math.pi / 60
    assert register_to_rad_s(1, RPM_PER_UNIT) == pytest.approx(one_unit)
    assert register_to_rad_s(-1023, RPM_PER_UNIT) == pytest.approx(-1023 * one_unit)
    assert rad_s_to_register(one_unit * 100, RPM_PER_UNIT) == 100


@given(st.integers(-1023, 1023))
def test_speed_units_round_trip(units: int) -> None:
    assert rad_s_to_register(register_to_rad_s(units, RPM_PER_UNIT), RPM_PER_UNIT) == units


def test_bit_10_is_clockwise_and_negative() -> None:
    assert decode_signed_magnitude(100) == 100
    assert decode_signed_magnitude(0x400 | 100) == -100
    assert decode_signed_magnitude(0x400) == 0
    assert load_percent_from_register(0x400 | 500) == pytest.approx(-50.0)
    assert load_percent_from_register(1023) == pytest.approx(102.3)


# -- connect ----------------------------------------------------------------------------------


@over_protocols
def test_connect_checks_the_model_within_the_protocol(protocol: float) -> None:
    facts = FACTS[protocol]
    model, servo_id = facts.present
    bus, _ = kinematic_bus(facts.present, (facts.expected, 15), protocol=protocol)
    servo_driver(bus, servo_id, model).connect()
    servo_driver(bus, 15, facts.expected).connect()
    with pytest.raises(WrongModelError) as caught:
        servo_driver(bus, servo_id, facts.expected).connect()
    message = str(caught.value)
    found, wanted = control_table(model).model_number, control_table(facts.expected).model_number
    assert f"servo {servo_id} is {model} (model number {found})" in message
    assert f"expected {facts.expected} (model number {wanted})" in message
    assert isinstance(caught.value, ValueError)


@over_protocols
def test_connect_to_an_absent_servo_times_out(protocol: float) -> None:
    model = FACTS[protocol].driven
    bus, _ = kinematic_bus((model, 11), protocol=protocol)
    with pytest.raises(BusTimeoutError, match=r"servo 12 .* at 1000000 bps on virtual") as caught:
        servo_driver(bus, 12, model).connect()
    assert "check the servo's ID, its baud rate" in str(caught.value)
    assert "nicu-arm" not in str(caught.value)  # the HAL names no command


def test_every_control_table_has_a_driver_and_only_behaviour_has_a_class() -> None:
    bus, _ = kinematic_bus(("MX-64", 11))
    assert known_drivers() == known_models()
    for model in known_drivers():
        driver = servo_driver(bus, 1, model)
        assert (driver.model, driver.table.model) == (model, model)
        assert type(driver) is (MX64 if model == "MX-64" else DynamixelServo)
    with pytest.raises(KeyError, match="no control table for model 'MX-106'; known models"):
        servo_driver(bus, 1, "MX-106")


def test_a_new_control_table_is_a_new_driver(monkeypatch: pytest.MonkeyPatch) -> None:
    """A model added as data (its control table) gets a working driver with no code."""
    table = dataclasses.replace(control_table("MX-28"), model="MX-28T")
    tables = {**control_table_module._packaged_tables(), "MX-28T": table}
    monkeypatch.setattr(control_table_module, "_packaged_tables", lambda: tables)
    bus, _ = kinematic_bus(("MX-28", 15))
    servo = servo_driver(bus, 15, "MX-28T")
    servo.connect()  # the same model number as the MX-28's
    assert servo.status().model == "MX-28T" and "MX-28T" in known_drivers()


# -- registers and motion ---------------------------------------------------------------------


@over_protocols
def test_registers_by_name_and_refusal_before_sending(protocol: float) -> None:
    model = FACTS[protocol].driven
    bus, _ = kinematic_bus((model, 11), protocol=protocol)
    servo = servo_driver(bus, 11, model)
    p_gain = servo.roles.gains[0]
    servo.write(p_gain, 40)
    assert servo.read(p_gain) == 40
    with pytest.raises(RegisterAccessError):
        servo.write("present_position", 1)
    with pytest.raises(KeyError, match=rf"{re.escape(model)} has no register 'nope'"):
        servo.read("nope")


@over_protocols
def test_torque_on_off_and_close(protocol: float) -> None:
    model = FACTS[protocol].driven
    bus, virtual = kinematic_bus((model, 11), protocol=protocol)
    servo = servo_driver(bus, 11, model)
    servo.torque_on()
    assert virtual.servo(11).register_value("torque_enable") == 1
    servo.close()
    assert virtual.servo(11).register_value("torque_enable") == 0


@over_protocols
def test_goal_in_radians_moves_the_shaft_clockwise_with_negative_speed(protocol: float) -> None:
    facts = FACTS[protocol]
    bus, virtual = kinematic_bus((facts.driven, 11), protocol=protocol)
    servo = servo_driver(bus, 11, facts.driven)
    servo.torque_on()
    servo.set_moving_speed(2.0)  # rad/s: Moving Speed (1.0) or Profile Velocity (2.0)
    rpm_per_unit = control_table(facts.driven).physical.speed_unit_rpm
    assert servo.read(servo.roles.speed_cap) == rad_s_to_register(2.0, rpm_per_unit)
    servo.set_goal(math.pi / 2)
    assert servo.read("goal_position") == 1024
    virtual.wait(0.1)
    assert servo.speed() == pytest.approx(-2.0, abs=facts.driven_speed_tolerance)
    assert servo.position() < math.pi - 0.15
    virtual.wait(1.0)
    assert servo.position_ticks() == 1024
    assert servo.position() == pytest.approx(math.pi / 2)
    assert servo.speed() == 0.0


@over_protocols
def test_moving_speed_limits(protocol: float) -> None:
    facts = FACTS[protocol]
    bus, _ = kinematic_bus((facts.speed_capped, 15), protocol=protocol)
    servo = servo_driver(bus, 15, facts.speed_capped)
    speed_cap = servo.roles.speed_cap
    servo.set_moving_speed(None)
    assert servo.read(speed_cap) == 0
    servo.set_moving_speed(1e-6)  # not 0, which would mean full speed (no cap)
    assert servo.read(speed_cap) == 1
    with pytest.raises(ValueError, match="positive"):
        servo.set_moving_speed(0.0)
    with pytest.raises(ValueError, match="above the maximum"):
        servo.set_moving_speed(facts.too_fast)


@pytest.mark.parametrize(
    ("model", "register"),
    [("MX-64", "present_load"), ("XM430-W350", "present_current"), ("XL430-W250", "present_load")],
)
def test_load_comes_from_present_current_or_present_load(model: str, register: str) -> None:
    roles = roles_for(control_table(model))
    assert roles.present_load == register
    assert roles.load_percent(roles.encode_load(-0.5)) == pytest.approx(-50.0, abs=0.1)
    assert roles.load_percent(roles.encode_load(0.25)) == pytest.approx(25.0, abs=0.1)


# -- status -----------------------------------------------------------------------------------


@pytest.mark.parametrize("model", known_models())
def test_status_reports_every_field(model: str) -> None:
    table = control_table(model)
    bus, _ = kinematic_bus((model, 11), protocol=table.protocol)
    servo = servo_driver(bus, 11, model)
    servo.connect()
    assert servo.operating_mode() == POSITION_MODE
    status = servo.status()
    assert status.servo_id == 11 and status.model == model
    assert status.position_ticks == 2048
    assert status.position_rad == pytest.approx(math.pi)
    assert status.speed_rad_s == 0.0 and status.load_percent == 0.0
    assert status.voltage_v == pytest.approx(12.0) and status.temperature_c == 30.0
    assert not status.torque_enabled
    assert status.torque_limit == table[servo.roles.torque_cap_at_power_on].initial
    assert status.torque_limit == servo.roles.torque_full_scale  # 1023 (1.0), 885 (2.0): 100 %
    assert status.error_bits == 0 and status.errors == []


@over_protocols
def test_status_reports_error_bits_instead_of_raising(protocol: float) -> None:
    facts = FACTS[protocol]
    bus, virtual = kinematic_bus((facts.shutdown, 15), protocol=protocol)
    servo = servo_driver(bus, 15, facts.shutdown)
    servo.torque_on()
    virtual.servo(15).set_temperature(90)
    with pytest.raises(OverheatingError):
        servo.temperature()
    status = servo.status()
    assert status.errors == [facts.shutdown_error]
    assert status.temperature_c == 90.0
    if protocol == 1.0:
        assert status.error_bits == OverheatingError.bit
        assert status.torque_limit == 0  # the default Shutdown mask cut the torque
    else:
        assert not status.torque_enabled  # the default Shutdown mask turned the torque off


# -- Protocol 1.0 only ------------------------------------------------------------------------


def test_voltage_temperature_and_current_in_si_units() -> None:
    """The MX-64 (1.0) has a Current register (4.5 mA per unit around 2048)."""
    bus, virtual = kinematic_bus(("MX-64", 11))
    servo = servo_driver(bus, 11, "MX-64")
    virtual.servo(11).set_supply_voltage(11.1)
    virtual.servo(11).set_temperature(42)
    assert servo.voltage() == pytest.approx(11.1)
    assert servo.temperature() == 42.0
    assert servo.current() == pytest.approx(0.0)
    servo.write("current", 2048 + 100)
    assert servo.current() == pytest.approx(0.45)
    assert servo.load_percent() == 0.0
