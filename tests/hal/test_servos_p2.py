"""hal.servos on Protocol 2.0: the same drivers on the X-series layout (the 2.0 twins of
test_servos.py where the semantics exist), by register roles."""

from __future__ import annotations

import math

import pytest
from kinematic_bus import kinematic_bus

from hal.bus import Bus
from hal.control_table import control_table
from hal.errors import OverheatingError, WrongModelError
from hal.register_roles import roles_for
from hal.servos import servo_driver
from hal.units import rad_s_to_register
from hal.virtual import VirtualBus

RPM_PER_UNIT = 0.229
MODELS_2 = ["MX-64(2.0)", "MX-28(2.0)", "XM430-W350", "XL430-W250", "XL330-M288"]


def arm(*specs: tuple[str, int]) -> tuple[Bus, VirtualBus]:
    """A 2.0 bus with kinematic servos ``(model, id)`` (see :func:`kinematic_bus`)."""
    return kinematic_bus(*specs, protocol=2.0)


@pytest.mark.parametrize("model", MODELS_2)
def test_driver_for_every_2_0_model_connects_and_reports(model: str) -> None:
    bus, _ = arm((model, 3))
    servo = servo_driver(bus, 3, model)
    servo.connect()
    assert servo.operating_mode() == 3
    status = servo.status()
    assert (status.model, status.position_ticks) == (model, 2048)
    assert status.position_rad == pytest.approx(math.pi)
    assert status.voltage_v == pytest.approx(12.0) and status.temperature_c == 30.0
    assert (
        not status.torque_enabled
        and status.torque_limit == control_table(model)["pwm_limit"].initial
    )
    assert status.errors == []


def test_connect_checks_the_model_within_the_protocol() -> None:
    bus, _ = arm(("XL430-W250", 1))
    with pytest.raises(WrongModelError, match=r"servo 1 is XL430-W250 \(model number 1060\)"):
        servo_driver(bus, 1, "XM430-W350").connect()


def test_goal_in_radians_moves_the_shaft_with_a_signed_velocity() -> None:
    bus, virtual = arm(("XM430-W350", 11))
    servo = servo_driver(bus, 11, "XM430-W350")
    servo.torque_on()
    servo.set_moving_speed(2.0)  # rad/s: Profile Velocity
    assert servo.read("profile_velocity") == rad_s_to_register(2.0, RPM_PER_UNIT)
    servo.set_goal(math.pi / 2)
    assert servo.read("goal_position") == 1024
    virtual.wait(0.1)
    assert servo.speed() == pytest.approx(-2.0, abs=0.03)
    virtual.wait(1.0)
    assert servo.position_ticks() == 1024
    assert servo.speed() == 0.0


def test_moving_speed_limits_on_profile_velocity() -> None:
    bus, _ = arm(("XL330-M288", 2))
    servo = servo_driver(bus, 2, "XL330-M288")
    servo.set_moving_speed(None)
    assert servo.read("profile_velocity") == 0
    servo.set_moving_speed(1e-6)  # not 0, which would mean no limit
    assert servo.read("profile_velocity") == 1
    with pytest.raises(ValueError, match="positive"):
        servo.set_moving_speed(0.0)
    with pytest.raises(ValueError, match="above the maximum"):
        servo.set_moving_speed(1000.0)


@pytest.mark.parametrize(
    ("model", "register"), [("XM430-W350", "present_current"), ("XL430-W250", "present_load")]
)
def test_load_comes_from_present_current_or_present_load(model: str, register: str) -> None:
    roles = roles_for(control_table(model))
    assert roles.present_load == register
    assert roles.load_percent(roles.encode_load(-0.5)) == pytest.approx(-50.0, abs=0.1)
    assert roles.load_percent(roles.encode_load(0.25)) == pytest.approx(25.0, abs=0.1)


def test_status_reports_the_alert_instead_of_raising() -> None:
    bus, virtual = arm(("MX-28(2.0)", 15))
    servo = servo_driver(bus, 15, "MX-28(2.0)")
    servo.torque_on()
    virtual.servo(15).set_temperature(90)
    with pytest.raises(OverheatingError):
        servo.temperature()
    status = servo.status()
    assert status.errors == ["hardware alert (overheating error)"]
    assert status.temperature_c == 90.0
    assert not status.torque_enabled  # the default Shutdown mask turned the torque off
