"""hal.errors: one row per servo error, and the exception a status error byte raises."""

from __future__ import annotations

from hypothesis import given
from hypothesis import strategies as st

from hal import errors
from hal.errors import (
    SERVO_ERRORS,
    OverheatingError,
    OverloadError,
    ServoError,
    describe_error_bits,
    servo_error_from_bits,
)


def test_every_servo_error_class_has_exactly_one_row() -> None:
    classes = {
        value
        for value in vars(errors).values()
        if isinstance(value, type) and issubclass(value, ServoError) and value is not ServoError
    }
    rows = [row[0] for row in SERVO_ERRORS]
    assert sorted(rows, key=str) == sorted(classes, key=str) and len(rows) == len(set(rows))


def test_the_protocol_1_bits_are_the_eight_bits_but_the_top_one_once_each() -> None:
    bits = [bit for _, bit, _, _ in SERVO_ERRORS if bit]
    assert sorted(bits) == [1 << n for n in range(7)]


def test_the_most_serious_bit_names_the_exception_and_all_bits_are_told() -> None:
    error = servo_error_from_bits(12, OverheatingError.bit | OverloadError.bit, "status")
    assert type(error) is OverloadError
    assert error.names == ["overheating error", "overload error"]
    assert "servo 12 reported overheating error, overload error (error byte 0x24)" in str(error)
    assert error.advice.startswith("torque is off")


@given(st.integers(min_value=0, max_value=0x7F))
def test_every_error_byte_is_described_bit_by_bit(bits: int) -> None:
    names = describe_error_bits(bits)
    assert len(names) == bin(bits).count("1")
    error = servo_error_from_bits(1, bits)
    assert isinstance(error, ServoError) and error.bits == bits
