"""Protocol 2.0 instruction dispatch of a virtual servo: what each instruction does and answers.

:class:`Protocol2Dispatch` executes the packets of :mod:`hal.protocol2` on a servo's
:class:`~hal.virtual.memory.MemoryImage` and :class:`~hal.virtual.firmware.Firmware` (the same
two parts the Protocol 1.0 dispatch uses) and answers with 2.0 status packets. Rules this
emulation follows; where the manual leaves a case open the choice is said:

Replies
    Status Return Level 0 answers PING only, 1 also READ, SYNC_READ, FAST_SYNC_READ and
    BULK_READ, 2 every instruction. Broadcast (ID 0xFE) instructions are executed and not
    answered, except PING (every servo answers, the bus puts them in ID order), SYNC_READ /
    BULK_READ (each servo named answers with its block, in request order) and FAST_SYNC_READ
    (the named servos' blocks form one fast status packet,
    :func:`hal.protocol2.encode_fast_status`, which the bus assembles; the segments follow each
    other without Return Delay). A WRITE to ID or Baud Rate, FACTORY_RESET and REBOOT take
    effect after the reply. A servo without power answers nothing.

The error field (low 7 bits; the instruction changes nothing when it is set)
    1 result fail: Torque Enable = 1 written while Hardware Error Status is not 0 (a shut-down
    servo needs a REBOOT first; our choice of code). 2 instruction: an unknown instruction (CLEAR
    and FAST_BULK_READ included), a parameter block of the wrong shape, ACTION
    with nothing registered, a group instruction sent to a single ID, FACTORY_RESET with an
    option other than 0x01, 0x02, 0xFF. 3 CRC: a packet with a bad CRC (or malformed stuffing)
    is not executed; the servo it names answers with this code. 4 data range: a value outside the
    register's valid range, a READ outside the table. 5 data length: data that does not cover
    whole registers (half a register, a byte of no register). 6 data limit: a Goal Position
    outside Min / Max Position Limit in position mode (Operating Mode 3). 7 access: a write to a
    read-only register, an EEPROM write while Torque Enable = 1.

Hardware alert (bit 7)
    Set in every status packet while Hardware Error Status (address 70) is not 0: the firmware
    latches there the conditions (0x01 input voltage, 0x04 overheating, 0x20 overload) that met
    the Shutdown mask, turns Torque Enable off, and keeps them until REBOOT or a power cycle.

FACTORY_RESET's option: 0xFF resets every EEPROM value, 0x01 all but the ID, 0x02 all but the ID
and the Baud Rate.
"""

from __future__ import annotations

import logging

from hal.packet_stream import InstructionPacket, ParsedPacket
from hal.protocol2 import (
    ACCESS_ERROR,
    ACTION,
    ALERT_BIT,
    BULK_READ,
    BULK_WRITE,
    CRC_ERROR,
    DATA_LENGTH_ERROR,
    DATA_LIMIT_ERROR,
    DATA_RANGE_ERROR,
    FACTORY_RESET,
    FAST_SYNC_READ,
    INSTRUCTION_ERROR,
    PING,
    READ,
    REBOOT,
    REG_WRITE,
    RESULT_FAIL,
    SYNC_READ,
    SYNC_WRITE,
    WRITE,
    GroupEntry,
    bulk_read_entries,
    bulk_write_entries,
    encode_status,
    sync_read_request,
    sync_write_entries,
)
from hal.virtual.dispatch import InstructionDispatch
from hal.virtual.firmware import Firmware
from hal.virtual.memory import WriteCheck
from hal.virtual.reply_order import ReplyOrder

__all__ = ["Protocol2Dispatch", "reply_order"]

_log = logging.getLogger(__name__)

_WRITE_ERRORS = {
    WriteCheck.OK: 0,
    WriteCheck.NO_REGISTER: DATA_LENGTH_ERROR,
    WriteCheck.READ_ONLY: ACCESS_ERROR,
    WriteCheck.OUT_OF_RANGE: DATA_RANGE_ERROR,
    WriteCheck.LOCKED: ACCESS_ERROR,
    WriteCheck.ANGLE_LIMIT: DATA_LIMIT_ERROR,
}
_INSTRUCTION = (INSTRUCTION_ERROR, b"")
_BROADCAST_REPLIES = (PING, SYNC_READ, FAST_SYNC_READ, BULK_READ)
_READS = (READ, SYNC_READ, FAST_SYNC_READ, BULK_READ)
_RESET_KEEPS = {0xFF: (), 0x01: ("id",), 0x02: ("id", "baud_rate")}


def reply_order(packet: InstructionPacket) -> ReplyOrder | None:
    """Who answers a broadcast packet (see :class:`~hal.virtual.reply_order.ReplyOrder`): PING
    every servo by ID, SYNC_READ and BULK_READ the listed ones in request order, FAST_SYNC_READ
    the listed ones in one fast status packet; None for a packet nobody answers."""
    code = packet.instruction
    if code == PING:
        return ReplyOrder(None, False)
    if code in (SYNC_READ, FAST_SYNC_READ):
        request = sync_read_request(packet.params)
        if request is None:
            return ReplyOrder([], True)
        fast = request[1] if code == FAST_SYNC_READ else None
        return ReplyOrder(request[2], True, fast)
    if code == BULK_READ:
        return ReplyOrder(
            [entry.servo_id for entry in bulk_read_entries(packet.params) or ()], True
        )
    return None


def _word(data: bytes, at: int) -> int:
    return data[at] | data[at + 1] << 8


class Protocol2Dispatch(InstructionDispatch):
    """The Protocol 2.0 instruction set of one servo running ``firmware``."""

    ping = PING
    reads = _READS

    def __init__(self, firmware: Firmware) -> None:
        super().__init__(firmware)
        self._torque_enable_at = self._image.unsigned_at("torque_enable", 1)
        self._registered = firmware.roles.registered
        # what to run once the reply is built: ("reboot", ()) or ("reset", registers kept)
        self._after_reply: list[tuple[str, tuple[str, ...]]] = []

    def handle(self, packet: ParsedPacket | InstructionPacket, now: float) -> bytes | None:
        """Execute an instruction packet received at simulated time ``now`` (s).

        Returns the status packet's bytes, or None when the servo stays silent (another ID,
        broadcast, Status Return Level, no power). Never raises for any packet content.
        """
        addressed = self._addressed(packet, now)
        if addressed is None:
            return None
        firmware = self._firmware
        instruction, check_ok = addressed.instruction, addressed.check_ok
        code = instruction.instruction
        answers = self._answers(code)  # the level before the instruction changes it
        result = self._execute(instruction, addressed.broadcast) if check_ok else (CRC_ERROR, b"")
        firmware.apply_shutdown(firmware.condition_bits())
        error, params = result if result is not None else (0, b"")
        if firmware.hardware_error:
            error |= ALERT_BIT
        reply = encode_status(addressed.own_id, error, params)
        self._run_after_reply()
        if result is None:
            return None
        if addressed.broadcast and (code not in _BROADCAST_REPLIES or not check_ok):
            return None
        return reply if answers else None

    def _run_after_reply(self) -> None:
        for action, kept in self._after_reply:
            if action == "reboot":
                self._firmware.power_cycle()
                continue
            values = {name: self._image.get(name) for name in kept}
            self._firmware.factory_reset()
            for name, value in values.items():
                self._image.set(name, value)
        self._after_reply.clear()

    def _execute(self, packet: InstructionPacket, broadcast: bool) -> tuple[int, bytes] | None:
        """(error code, reply parameters), or None for no status packet at all."""
        code, params = packet.instruction, packet.params
        if code in (SYNC_READ, FAST_SYNC_READ):  # the frequent ones first
            if not broadcast:
                return _INSTRUCTION
            request = sync_read_request(params)
            if request is None:
                return _INSTRUCTION
            address, length, ids = request
            return self._read(address, length) if self._own_id() in ids else None
        if code == SYNC_WRITE:
            return self._group_write(sync_write_entries(params), broadcast)
        if code == BULK_READ:
            if not broadcast:
                return _INSTRUCTION
            own = self._own_entry(bulk_read_entries(params))
            return None if own is None else self._read(own.address, own.length)
        if code == BULK_WRITE:
            return self._group_write(bulk_write_entries(params), broadcast)
        if code == PING:
            if params:
                return _INSTRUCTION
            model = self._image.get("model_number")
            return 0, bytes((model & 0xFF, model >> 8, self._image.get("firmware_version")))
        if code == READ:
            if len(params) != 4:
                return _INSTRUCTION
            return self._read(_word(params, 0), _word(params, 2))
        if code in (WRITE, REG_WRITE):
            if len(params) < 3:
                return _INSTRUCTION
            address, data = _word(params, 0), params[2:]
            if code == WRITE:
                return self._write(address, data), b""
            return self._register(address, data), b""
        if code == ACTION:
            registered = self._image.registered
            if params or registered is None:
                return _INSTRUCTION
            self._image.registered = None
            self._image.set(self._registered, 0)
            return self._write(*registered), b""
        if code == FACTORY_RESET:
            if len(params) != 1 or params[0] not in _RESET_KEEPS:
                return _INSTRUCTION
            self._after_reply.append(("reset", _RESET_KEEPS[params[0]]))
            return 0, b""
        if code == REBOOT:
            if params:
                return _INSTRUCTION
            self._after_reply.append(("reboot", ()))
            return 0, b""
        return _INSTRUCTION

    def _own_id(self) -> int:
        return self._memory[self._id_at]

    def _own_entry(self, entries: list[GroupEntry] | None) -> GroupEntry | None:
        own_id = self._own_id()
        for entry in entries or ():
            if entry.servo_id == own_id:
                return entry
        return None

    def _group_write(
        self, entries: list[GroupEntry] | None, broadcast: bool
    ) -> tuple[int, bytes] | None:
        if not broadcast:
            return _INSTRUCTION
        own = self._own_entry(entries)
        if own is not None:
            self._write(own.address, own.data)
        return None

    def _read(self, address: int, length: int) -> tuple[int, bytes]:
        if not self._image.readable(address, length):
            return DATA_RANGE_ERROR, b""
        self._firmware.refresh_present()
        return 0, bytes(self._memory[address : address + length])

    def _check(self, address: int, data: bytes) -> int:
        error = _WRITE_ERRORS[self._image.check_write(address, data)]
        torque_at = self._torque_enable_at
        enables = address <= torque_at < address + len(data) and data[torque_at - address] == 1
        if not error and enables and self._firmware.hardware_error:
            return RESULT_FAIL
        return error

    def _register(self, address: int, data: bytes) -> int:
        error = self._check(address, data)
        if not error:
            self._image.registered = (address, bytes(data))
            self._image.set(self._registered, 1)
        return error

    def _write(self, address: int, data: bytes) -> int:
        error = self._check(address, data)
        if error:
            return error
        names = self._image.write(address, data)
        self._firmware.after_write(names)
        if _log.isEnabledFor(logging.DEBUG):
            _log.debug("servo %d wrote %s", self._own_id(), sorted(names))
        return 0
