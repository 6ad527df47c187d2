"""Every packaged control table has the registers its protocol's roles name, and the roles'
conversions invert each other."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from hal.control_table import control_table, known_models
from hal.register_roles import roles_for
from hal.wire import HARDWARE_ERROR_STATUS_ADDRESS


@pytest.mark.parametrize("model", known_models())
def test_every_role_names_a_register_of_the_table(model: str) -> None:
    table = control_table(model)
    roles = roles_for(table)
    assert roles.protocol == table.protocol
    names = [
        roles.speed_cap,
        roles.torque_cap,
        roles.torque_cap_at_power_on,
        roles.goal_low,
        roles.goal_high,
        roles.present_speed,
        roles.present_load,
        roles.present_voltage,
        roles.registered,
        *roles.gains,
    ]
    for name in names:
        assert name in table, name
    assert table[roles.speed_cap].writable and table[roles.torque_cap].writable
    assert table[roles.torque_cap_at_power_on].area == "eeprom"
    if table.protocol == 2.0:
        assert table["hardware_error_status"].address == HARDWARE_ERROR_STATUS_ADDRESS
        assert table["operating_mode"].area == "eeprom"


@pytest.mark.parametrize("model", known_models())
@given(st.floats(-1.0, 1.0))
def test_load_encoding_round_trips(model: str, fraction: float) -> None:
    roles = roles_for(control_table(model))
    resolution = 100.0 / roles.load_units_at_stall
    assert roles.load_percent(roles.encode_load(fraction)) == pytest.approx(
        100 * fraction, abs=resolution
    )


@pytest.mark.parametrize("model", known_models())
@given(st.integers(-1023, 1023))
def test_speed_encoding_round_trips(model: str, units: int) -> None:
    roles = roles_for(control_table(model))
    assert roles.decode_speed(roles.encode_speed(units)) == units


def test_a_2_0_position_gain_is_the_1_0_gain_of_the_same_stiffness() -> None:
    roles = roles_for(control_table("XM430-W350"))
    assert roles.drive_gains(512, 0, 0) == (32, 0, 0)  # Kp = 512/128 = 32/8 = 4
