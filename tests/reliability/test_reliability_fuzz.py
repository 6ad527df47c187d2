"""Fuzzing the virtual servo with random byte streams on both protocols: nothing escapes, every
reply is a well-formed status packet, and its error bits (1.0) or error code (2.0) are right."""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from protocols import over_protocols
from wires import BAUD, WIRES, Status, Wire

from hal.errors import ServoChecksumError
from hal.virtual import VirtualBus, VirtualServo

CHUNK_REPLIES_NEVER_COLLIDE = {1.0: False, 2.0: True}
"""Whether the replies to one chunk of random bytes always parse as status packets. Replies
collide on the wire as on a real bus wherever a packet ends before an earlier one's reply has
(a servo that is answering does not hear the bus, but the others do). On 2.0 a status packet
can be longer than the shortest instruction, so back-to-back packets (the whole stream) collide,
one chunk's do not. On 1.0 a packet with a bad checksum can hold another header, which the
servos find again a few bytes later, so one chunk's two replies collide when two servos answer
(``ff ff 01 02 ff ff 02 02 00 00``): there every reply that arrives whole (its checksum right)
must be well formed, and nothing may raise."""


fuzz = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def make_bus(wire: Wire) -> VirtualBus:
    return VirtualBus([VirtualServo(wire.model, servo_id=i, baudrate=BAUD) for i in (1, 2)])


def chunks_of(wire: Wire) -> st.SearchStrategy[list[bytes]]:
    """Random bytes, (partial) headers and whole instruction packets of ``wire``'s protocol."""
    header = wire.codes.HEADER
    return st.lists(
        st.one_of(
            st.binary(max_size=40),
            st.sampled_from([header, header + b"\x01", b"\xff\xff\xfe", b"\xff\xff\xfd"]),
            st.builds(
                wire.codes.encode_instruction,
                st.sampled_from([1, 2, 0xFE]),
                st.integers(0, 255),
                st.binary(max_size=12),
            ),
        ),
        max_size=12,
    )


def assert_well_formed(wire: Wire, replies: list[Status]) -> None:
    """Every reply is a status packet (checked by :meth:`Wire.status`) with a known error."""
    for servo_id, error, _ in replies:
        assert servo_id < 0xFE  # any ID, changed by a random WRITE, but no broadcast
        assert wire.is_known_error(error)


@over_protocols
@fuzz
@given(data=st.data())
def test_random_byte_streams_never_raise_and_every_reply_is_well_formed(
    protocol: float, data: st.DataObject
) -> None:
    wire = WIRES[protocol]
    chunks = data.draw(chunks_of(wire))
    bus = make_bus(wire)
    for chunk in chunks:
        if CHUNK_REPLIES_NEVER_COLLIDE[protocol]:
            assert_well_formed(wire, wire.replies(bus, chunk))
        else:
            assert_well_formed(wire, whole_replies(wire, wire.answer(bus, chunk)))
    whole = make_bus(wire)  # the whole stream at once: replies may collide
    assert_well_formed(wire, whole_replies(wire, wire.answer(whole, b"".join(chunks))))


def whole_replies(wire: Wire, sent: bytes) -> list[Status]:
    """The status packets in ``sent`` that arrived whole (checksum or CRC right)."""
    parsed = wire.codes.InstructionParser().feed(sent)
    return [wire.status(p) for p in parsed if p.checksum_ok]


def test_colliding_replies_are_told_apart_from_whole_ones() -> None:
    """A 1.0 packet with a bad checksum that holds servo 2's header: servo 1 answers the first,
    servo 2 the one it finds inside, and the two replies collide; the same with one servo, which
    does not hear the bus while it answers, gives one whole reply."""
    wire = WIRES[1.0]
    sent = wire.answer(make_bus(wire), bytes.fromhex("ffff0102ffff02020000"))
    assert sent == bytes.fromhex("ffff010210ffecff020210eb")
    assert whole_replies(wire, sent) == []
    alone = wire.answer(make_bus(wire), bytes.fromhex("ffff0102ffff01020000"))
    assert whole_replies(wire, alone) == [(1, ServoChecksumError.bit, b"")]


@over_protocols
@fuzz
@given(data=st.data(), params=st.binary(max_size=20))
def test_an_unknown_instruction_gets_the_instruction_error(
    protocol: float, data: st.DataObject, params: bytes
) -> None:
    wire = WIRES[protocol]
    code = data.draw(st.integers(0, 255).filter(lambda c: c not in wire.known_instructions))
    assert wire.send(make_bus(wire), 1, code, params) == [(1, wire.instruction_error, b"")]


@over_protocols
@fuzz
@given(data=st.data())
def test_a_read_is_answered_with_the_data_or_the_range_error(
    protocol: float, data: st.DataObject
) -> None:
    wire = WIRES[protocol]
    largest = 255 if wire.address_bytes == 1 else 300  # 2.0: past the one-byte values too
    address, length = data.draw(st.integers(0, largest)), data.draw(st.integers(0, largest))
    params = wire.number(address) + wire.number(length)
    [(servo_id, error, read)] = wire.send(make_bus(wire), 1, wire.codes.READ, params)
    table = wire.table
    covered = {a for register in table.registers for a in range(register.address, register.end)}
    inside = length > 0 and address + length <= table.size and address in covered
    assert servo_id == 1
    assert (error, len(read)) == ((0, length) if inside else (wire.range_error, 0))


@over_protocols
@fuzz
@given(code=st.integers(0, 255), params=st.binary(max_size=20), flip=st.integers(1, 255))
def test_a_corrupted_checksum_gets_the_checksum_error_and_changes_nothing(
    protocol: float, code: int, params: bytes, flip: int
) -> None:
    wire = WIRES[protocol]
    bus = make_bus(wire)
    before = [servo.memory for servo in bus.servos]
    packet = bytearray(wire.codes.encode_instruction(1, code, params))
    packet[-1] ^= flip
    assert wire.replies(bus, bytes(packet)) == [(1, wire.checksum_error, b"")]
    assert [servo.memory for servo in bus.servos] == before
