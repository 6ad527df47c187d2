"""Protocol 1.0 instruction dispatch of a virtual servo: what each instruction does and answers.

:class:`Protocol1Dispatch` executes the packets of :mod:`hal.protocol1` on a servo's
:class:`~hal.virtual.memory.MemoryImage` and :class:`~hal.virtual.firmware.Firmware`, and turns
their verdicts into the status packet's error byte. Rules this emulation follows (the manual
leaves several of them open):

Replies
    Status Return Level 0 answers PING only, 1 also READ and BULK_READ, 2 every instruction.
    Broadcast (ID 0xFE) instructions are executed and never answered, except BULK_READ, which
    each servo named in it answers with its own block (the bus puts the replies in order).
    A reply leaves 2 us x Return Delay Time after the instruction's last byte; the bus schedules
    it. A WRITE to ID or Baud Rate (or FACTORY_RESET) takes effect after the reply: the reply
    still carries the old ID at the old baud rate. A servo without power answers nothing.

Range error bit (0x08): the instruction changes nothing
    A READ the memory refuses (then the status packet carries no data bytes), a WRITE or
    REG_WRITE it refuses (:class:`~hal.virtual.memory.WriteCheck`; the rules are in
    :mod:`hal.virtual.memory`), FACTORY_RESET while Lock = 1.

Other instruction bits
    Angle Limit (0x02): a WRITE whose Goal Position lies outside [CW, CCW Angle Limit] in joint
    mode; nothing of that WRITE is taken.
    Checksum (0x10): a packet with a bad checksum is not executed; the servo it names answers it
    with this bit (subject to the Status Return Level of its instruction byte, as received).
    Instruction (0x40): an unknown instruction, a wrong parameter count, ACTION with nothing
    registered, SYNC_WRITE or BULK_READ sent to a single ID instead of the broadcast ID.

Every status packet also carries the firmware's active conditions
(:meth:`~hal.virtual.firmware.Firmware.condition_bits`), and its error byte goes through the
Shutdown mask (:meth:`~hal.virtual.firmware.Firmware.apply_shutdown`). A SYNC_WRITE whose
parameters are malformed, or that does not name the servo, changes nothing.
"""

from __future__ import annotations

import logging

from hal.errors import AngleLimitError, InstructionError, RangeError, ServoChecksumError
from hal.packet_stream import InstructionPacket, ParsedPacket
from hal.protocol1 import (
    ACTION,
    BULK_READ,
    FACTORY_RESET,
    PING,
    READ,
    REG_WRITE,
    SYNC_WRITE,
    WRITE,
    bulk_read_entries,
    encode_status,
)
from hal.virtual.dispatch import InstructionDispatch
from hal.virtual.firmware import Firmware
from hal.virtual.memory import WriteCheck
from hal.virtual.reply_order import ReplyOrder

__all__ = ["Protocol1Dispatch", "reply_order"]

_log = logging.getLogger(__name__)

# the error bits of each WriteCheck verdict, by value
_WRITE_ERROR_BITS = {
    WriteCheck.OK: 0,
    WriteCheck.NO_REGISTER: RangeError.bit,
    WriteCheck.READ_ONLY: RangeError.bit,
    WriteCheck.OUT_OF_RANGE: RangeError.bit,
    WriteCheck.LOCKED: RangeError.bit,
    WriteCheck.ANGLE_LIMIT: AngleLimitError.bit,
}
_INSTRUCTION_ERROR = (InstructionError.bit, b"")


def reply_order(packet: InstructionPacket) -> ReplyOrder | None:
    """For a broadcast packet that servos answer (BULK_READ): the IDs in answer order, the chain
    stopping at the first listed servo that does not answer. None for any other."""
    if packet.instruction != BULK_READ:
        return None
    return ReplyOrder([entry.servo_id for entry in bulk_read_entries(packet.params) or ()], True)


class Protocol1Dispatch(InstructionDispatch):
    """The Protocol 1.0 instruction set of one servo running ``firmware``."""

    ping = PING
    reads = (READ, BULK_READ)

    def __init__(self, firmware: Firmware) -> None:
        super().__init__(firmware)
        self._bulk_entries: dict[bytes, tuple[int, int] | None] = {}  # BULK_READ params -> own

    def handle(self, packet: ParsedPacket | InstructionPacket, now: float) -> bytes | None:
        """Execute an instruction packet received at simulated time ``now`` (s).

        Returns the status packet's bytes, or None when the servo stays silent (another ID,
        broadcast, Status Return Level, no power). Never raises for any packet content.
        """
        addressed = self._addressed(packet, now)
        if addressed is None:
            return None
        instruction, broadcast = addressed.instruction, addressed.broadcast
        answers = self._answers(instruction.instruction)  # the level before the instruction
        if addressed.check_ok:
            result = self._execute(instruction, broadcast)
        else:
            result = (ServoChecksumError.bit, b"")
        if result is None:
            return None
        error, params = result
        firmware = self._firmware
        error |= firmware.condition_bits()
        firmware.apply_shutdown(error)
        if broadcast and instruction.instruction != BULK_READ:
            return None
        if not answers:
            return None
        return encode_status(addressed.own_id, error, params)

    def _execute(self, packet: InstructionPacket, broadcast: bool) -> tuple[int, bytes] | None:
        """(error bits, reply parameters), or None for no status packet at all."""
        code, params = packet.instruction, packet.params
        if code == BULK_READ:  # the frequent ones first (the codes are distinct)
            return self._bulk_read(params) if broadcast else _INSTRUCTION_ERROR
        if code == SYNC_WRITE:
            if not broadcast:
                return _INSTRUCTION_ERROR
            self._sync_write(params)
            return None
        if code == PING:
            return 0, b""
        if code == READ:
            if len(params) != 2:
                return _INSTRUCTION_ERROR
            return self._read(params[0], params[1])
        if code in (WRITE, REG_WRITE):
            if len(params) < 2:
                return _INSTRUCTION_ERROR
            if code == WRITE:
                return self._write(params[0], params[1:]), b""
            return self._register(params[0], params[1:]), b""
        if code == ACTION:
            registered = self._image.registered
            if registered is None:
                return _INSTRUCTION_ERROR
            self._image.registered = None
            self._image.set("registered", 0)
            return self._write(*registered), b""
        if code == FACTORY_RESET:
            if self._image.get("lock"):  # 1.0 tables have Lock
                return RangeError.bit, b""
            self._firmware.factory_reset()
            return 0, b""
        return _INSTRUCTION_ERROR

    def _read(self, address: int, length: int) -> tuple[int, bytes]:
        if not self._image.readable(address, length):
            return RangeError.bit, b""
        self._firmware.refresh_present()
        return 0, bytes(self._memory[address : address + length])

    def _bulk_read(self, params: bytes) -> tuple[int, bytes] | None:
        own_id = self._memory[self._id_at]
        key = bytes((own_id,)) + params
        if key in self._bulk_entries:
            own = self._bulk_entries[key]
        else:  # a client repeats the same BULK_READ: decode its parameters once
            own = None
            for entry in bulk_read_entries(params) or ():
                if entry.servo_id == own_id:
                    own = (entry.address, entry.length)
                    break
            if len(self._bulk_entries) >= 64:
                self._bulk_entries.clear()
            self._bulk_entries[key] = own
        return None if own is None else self._read(*own)

    def _sync_write(self, params: bytes) -> None:
        if len(params) < 2 or params[1] == 0 or (len(params) - 2) % (params[1] + 1):
            return
        address, length = params[0], params[1]
        own_id = self._memory[self._id_at]
        for i in range(2, len(params), length + 1):
            if params[i] == own_id:
                self._write(address, params[i + 1 : i + 1 + length])
                return

    def _register(self, address: int, data: bytes) -> int:
        check = self._image.check_write(address, data)
        if not check:
            self._image.registered = (address, bytes(data))
            self._image.set("registered", 1)
        return _WRITE_ERROR_BITS[check]

    def _write(self, address: int, data: bytes) -> int:
        check = self._image.check_write(address, data)
        if check:
            return _WRITE_ERROR_BITS[check]
        names = self._image.write(address, data)
        self._firmware.after_write(names)
        if _log.isEnabledFor(logging.DEBUG):
            _log.debug("servo %d wrote %s", self._memory[self._id_at], sorted(names))
        return 0
