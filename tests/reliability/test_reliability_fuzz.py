"""Fuzzing the virtual servo with random byte streams on both protocols: nothing escapes, every
reply is a well-formed status packet, and its error bits (1.0) or error code (2.0) are right."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from protocols import over_protocols

from hal import protocol1, protocol2
from hal.control_table import ControlTable, control_table
from hal.packet_stream import PacketStream, ParsedPacket
from hal.virtual import VirtualBus, VirtualServo

BAUD = 1_000_000
Reply = tuple[int, int, bytes, bool]
"""A status packet as (servo ID, error, data, checksum or CRC ok)."""


def _status_1(parsed: ParsedPacket) -> Reply:
    packet = parsed.packet  # a 1.0 status packet carries its error where the instruction goes
    return packet.servo_id, packet.instruction, packet.params, parsed.checksum_ok


def _status_2(parsed: ParsedPacket) -> Reply:
    packet = parsed.packet
    assert packet.instruction == protocol2.STATUS
    return packet.servo_id, packet.params[0], packet.params[1:], parsed.checksum_ok


@dataclass(frozen=True)
class Wire:
    """One protocol's packets, the virtual servo's answers and the model fuzzed on it."""

    model: str
    header: bytes
    encode_instruction: Callable[[int, int, bytes], bytes]
    parser: Callable[[], PacketStream]
    status: Callable[[ParsedPacket], Reply]
    known_instructions: frozenset[int]
    """The instruction codes the virtual servo executes."""
    read: int
    address_bytes: int
    """Bytes of a READ's address and of its length."""
    instruction_error: int
    range_error: int
    checksum_error: int
    known_error: Callable[[int], bool]
    whole_stream_replies_parse: bool
    """Whether the replies to back-to-back random packets parse as status packets: not on 2.0,
    where a status packet can be longer than the shortest instruction, so replies collide on
    the wire as on a real bus."""

    @property
    def table(self) -> ControlTable:
        return control_table(self.model)


WIRES = {
    1.0: Wire(
        model="MX-64",
        header=protocol1.HEADER,
        encode_instruction=protocol1.encode_instruction,
        parser=protocol1.InstructionParser,
        status=_status_1,
        known_instructions=frozenset(protocol1.INSTRUCTION_NAMES),
        read=protocol1.READ,
        address_bytes=1,
        instruction_error=0x40,  # the error bits
        range_error=0x08,
        checksum_error=0x10,
        known_error=lambda error: error & ~0x7F == 0,
        whole_stream_replies_parse=True,
    ),
    2.0: Wire(
        model="XM430-W350",
        header=protocol2.HEADER,
        encode_instruction=protocol2.encode_instruction,
        parser=protocol2.InstructionParser,
        status=_status_2,
        known_instructions=frozenset(
            {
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
        ),
        read=protocol2.READ,
        address_bytes=2,
        instruction_error=protocol2.INSTRUCTION_ERROR,  # the error codes
        range_error=protocol2.DATA_RANGE_ERROR,
        checksum_error=protocol2.CRC_ERROR,
        known_error=lambda error: error & 0x7F <= protocol2.ACCESS_ERROR,
        whole_stream_replies_parse=False,
    ),
}

fuzz = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def make_bus(wire: Wire) -> VirtualBus:
    return VirtualBus([VirtualServo(wire.model, servo_id=i, baudrate=BAUD) for i in (1, 2)])


def answer(bus: VirtualBus, data: bytes) -> bytes:
    """Write ``data``, let 50 ms pass; the bytes the servos sent."""
    bus.write(data, BAUD)
    bus.wait(0.05)
    return bus.read(1_000_000)


def replies(wire: Wire, bus: VirtualBus, data: bytes) -> list[Reply]:
    """:func:`answer`'s status packets."""
    return [wire.status(parsed) for parsed in wire.parser().feed(answer(bus, data))]


def chunks_of(protocol: float) -> st.SearchStrategy[list[bytes]]:
    """Random bytes, (partial) headers and whole instruction packets of ``protocol``."""
    header = WIRES[protocol].header
    return st.lists(
        st.one_of(
            st.binary(max_size=40),
            st.sampled_from([header, header + b"\x01", b"\xff\xff\xfe", b"\xff\xff\xfd"]),
            st.builds(
                WIRES[protocol].encode_instruction,
                st.sampled_from([1, 2, 0xFE]),
                st.integers(0, 255),
                st.binary(max_size=12),
            ),
        ),
        max_size=12,
    )


def assert_well_formed(wire: Wire, found: list[Reply]) -> None:
    for servo_id, error, _, checksum_ok in found:
        assert checksum_ok  # the servos only ever send well-formed status packets
        assert servo_id < 0xFE  # any ID, changed by a random WRITE, but no broadcast
        assert wire.known_error(error)


@over_protocols
@fuzz
@given(data=st.data())
def test_random_byte_streams_never_raise_and_every_reply_is_well_formed(
    protocol: float, data: st.DataObject
) -> None:
    wire, chunks = WIRES[protocol], data.draw(chunks_of(protocol))
    bus = make_bus(wire)
    for chunk in chunks:
        assert_well_formed(wire, replies(wire, bus, chunk))
    whole = make_bus(wire)  # the whole stream at once: nothing raises
    if wire.whole_stream_replies_parse:
        assert_well_formed(wire, replies(wire, whole, b"".join(chunks)))
    else:
        answer(whole, b"".join(chunks))  # replies that collided may parse as anything


@over_protocols
@fuzz
@given(data=st.data(), params=st.binary(max_size=20))
def test_an_unknown_instruction_gets_the_instruction_error(
    protocol: float, data: st.DataObject, params: bytes
) -> None:
    wire = WIRES[protocol]
    code = data.draw(st.integers(0, 255).filter(lambda c: c not in wire.known_instructions))
    assert replies(wire, make_bus(wire), wire.encode_instruction(1, code, params)) == [
        (1, wire.instruction_error, b"", True)
    ]


@over_protocols
@fuzz
@given(data=st.data())
def test_a_read_is_answered_with_the_data_or_the_range_error(
    protocol: float, data: st.DataObject
) -> None:
    wire = WIRES[protocol]
    largest = 255 if wire.address_bytes == 1 else 300  # 2.0: past the one-byte values too
    address, length = data.draw(st.integers(0, largest)), data.draw(st.integers(0, largest))
    params = address.to_bytes(wire.address_bytes, "little") + length.to_bytes(
        wire.address_bytes, "little"
    )
    [(servo_id, error, read, _)] = replies(
        wire, make_bus(wire), wire.encode_instruction(1, wire.read, params)
    )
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
    packet = bytearray(wire.encode_instruction(1, code, params))
    packet[-1] ^= flip
    assert replies(wire, bus, bytes(packet)) == [(1, wire.checksum_error, b"", True)]
    assert [servo.memory for servo in bus.servos] == before
