"""What both protocols' instruction dispatch share: which packets a servo takes, and whether
its Status Return Level lets it answer.

A servo takes a packet while it has power and the packet names its ID or the broadcast ID (the
same 0xFE on both protocols). Status Return Level 0 answers PING only, 1 also the reads, 2 every
instruction. Each protocol's dispatch (:mod:`hal.virtual.protocol1_dispatch`,
:mod:`hal.virtual.protocol2_dispatch`) says which of its instructions are reads and executes them.
"""

from __future__ import annotations

from typing import NamedTuple

from hal.packet_stream import InstructionPacket, ParsedPacket
from hal.protocol1 import BROADCAST_ID  # Protocol 2.0 takes the same broadcast ID from here
from hal.virtual.firmware import Firmware

__all__ = ["Addressed", "InstructionDispatch"]


class Addressed(NamedTuple):
    """A packet this servo takes: the instruction, whether its checksum (1.0) or CRC (2.0) was
    right, the servo's own ID and whether the packet was broadcast."""

    instruction: InstructionPacket
    check_ok: bool
    own_id: int
    broadcast: bool


class InstructionDispatch:
    """The part of a servo's dispatch that does not depend on the protocol."""

    ping: int
    """The protocol's PING code, answered at every Status Return Level."""
    reads: tuple[int, ...] = ()
    """Instruction codes answered from Status Return Level 1 on."""

    def __init__(self, firmware: Firmware) -> None:
        self._firmware = firmware
        self._image = firmware.image
        self._memory = firmware.image.data
        self._id_at = self._image.unsigned_at("id", 1)
        self._return_level_at = self._image.unsigned_at("status_return_level", 1)

    def _addressed(self, packet: ParsedPacket | InstructionPacket, now: float) -> Addressed | None:
        """The packet if this servo takes it (and its firmware's clock set to ``now``, s); None
        without power or for another ID."""
        if not self._firmware.powered:
            return None
        if isinstance(packet, ParsedPacket):
            check_ok, instruction = packet.checksum_ok, packet.packet
        else:
            check_ok, instruction = True, packet
        own_id = self._memory[self._id_at]
        broadcast = instruction.servo_id == BROADCAST_ID
        if not broadcast and instruction.servo_id != own_id:
            return None
        self._firmware.now = now
        return Addressed(instruction, check_ok, own_id, broadcast)

    def _answers(self, instruction: int) -> bool:
        """Whether the Status Return Level lets the servo answer ``instruction``."""
        return_level = self._memory[self._return_level_at]
        if instruction == self.ping:
            return True
        if instruction in self.reads:
            return return_level >= 1
        return return_level >= 2
