"""Fuzzing a Protocol 2.0 virtual servo with random byte streams: nothing escapes, every reply is
a well-formed status packet with a known error code."""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hal import protocol2
from hal.control_table import control_table
from hal.virtual import VirtualBus, VirtualServo

BAUD = 1_000_000
MODEL = "XM430-W350"
TABLE = control_table(MODEL)
TABLE_END = TABLE.size
COVERED = {a for register in TABLE.registers for a in range(register.address, register.end)}
KNOWN = {
    protocol2.PING,
    protocol2.READ,
    protocol2.WRITE,
    protocol2.REG_WRITE,
    protocol2.ACTION,
    protocol2.FACTORY_RESET,
    protocol2.REBOOT,
    protocol2.SYNC_READ,
    protocol2.FAST_SYNC_READ,
    protocol2.SYNC_WRITE,
    protocol2.BULK_READ,
    protocol2.BULK_WRITE,
}

fuzz = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def make_bus() -> VirtualBus:
    return VirtualBus([VirtualServo(MODEL, servo_id=i, baudrate=BAUD) for i in (1, 2)])


def answer(bus: VirtualBus, data: bytes) -> bytes:
    """Write ``data``, let 50 ms pass; the bytes the servos sent."""
    bus.write(data, BAUD)
    bus.wait(0.05)
    return bus.read(1_000_000)


def replies(bus: VirtualBus, data: bytes) -> list[tuple[int, int, bytes, bool]]:
    """:func:`answer`'s status packets as (id, error, data, CRC ok)."""
    found = []
    for parsed in protocol2.InstructionParser().feed(answer(bus, data)):
        packet = parsed.packet
        assert packet.instruction == protocol2.STATUS
        found.append((packet.servo_id, packet.params[0], packet.params[1:], parsed.checksum_ok))
    return found


@fuzz
@given(
    st.lists(
        st.one_of(
            st.binary(max_size=40),
            st.sampled_from([protocol2.HEADER, protocol2.HEADER + b"\x01", b"\xff\xff\xfd"]),
            st.builds(
                protocol2.encode_instruction,
                st.sampled_from([1, 2, 0xFE]),
                st.integers(0, 255),
                st.binary(max_size=12),
            ),
        ),
        max_size=12,
    )
)
def test_random_byte_streams_never_raise_and_every_reply_is_well_formed(
    chunks: list[bytes],
) -> None:
    # Back-to-back packets may draw replies that collide on the wire (a 2.0 status packet can
    # be longer than the shortest instruction), as on a real bus; one chunk at a time they don't.
    bus = make_bus()
    for chunk in chunks:
        for servo_id, error, _, crc_ok in replies(bus, chunk):
            assert crc_ok  # the servos only ever send well-formed status packets
            assert servo_id < 0xFE
            assert error & 0x7F <= protocol2.ACCESS_ERROR
    answer(make_bus(), b"".join(chunks))  # the whole stream at once: nothing raises (replies
    # that collided may parse as anything)


@fuzz
@given(st.integers(0, 255).filter(lambda code: code not in KNOWN), st.binary(max_size=20))
def test_an_unknown_instruction_gets_the_instruction_error(code: int, params: bytes) -> None:
    assert replies(make_bus(), protocol2.encode_instruction(1, code, params)) == [
        (1, protocol2.INSTRUCTION_ERROR, b"", True)
    ]


@fuzz
@given(st.integers(0, 300), st.integers(0, 300))
def test_a_read_is_answered_with_the_data_or_the_data_range_error(
    address: int, length: int
) -> None:
    params = address.to_bytes(2, "little") + length.to_bytes(2, "little")
    [(servo_id, error, data, _)] = replies(
        make_bus(), protocol2.encode_instruction(1, protocol2.READ, params)
    )
    inside = length > 0 and address + length <= TABLE_END and address in COVERED
    assert servo_id == 1
    assert (error, len(data)) == ((0, length) if inside else (protocol2.DATA_RANGE_ERROR, 0))


@fuzz
@given(st.integers(0, 255), st.binary(max_size=20), st.integers(1, 255))
def test_a_corrupted_crc_gets_the_crc_error_and_changes_nothing(
    code: int, params: bytes, flip: int
) -> None:
    bus = make_bus()
    before = [servo.memory for servo in bus.servos]
    packet = bytearray(protocol2.encode_instruction(1, code, params))
    packet[-1] ^= flip
    assert replies(bus, bytes(packet)) == [(1, protocol2.CRC_ERROR, b"", True)]
    assert [servo.memory for servo in bus.servos] == before
