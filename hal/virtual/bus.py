"""A virtual half-duplex Dynamixel bus with a simulated clock.

Timing model (all in simulated seconds, :attr:`VirtualBus.now`):

- Every byte takes 10 bit-times on the wire (8N1). :meth:`VirtualBus.write` puts the bytes on
  the bus back to back from ``now`` on and advances the clock to the end of the last one.
- A packet is executed when its last byte has arrived. Its reply starts the servo's Return Delay
  later and its bytes arrive one by one at the servo's baud rate; :meth:`VirtualBus.read` returns
  the bytes that have arrived by ``now``.
- BULK_READ: the listed servos answer in request order (a repeated ID once), each its Return
  Delay after the previous reply's last byte. Like the firmware, which waits to see the previous
  servo's status packet, the chain stops at the first listed servo that does not answer.
- Servos see only bytes sent at their own baud rate (within 3 %); other bytes are lost to them.
- The :class:`~hal.virtual.joint_model.World` is advanced with the clock, so a READ sees the shaft
  where it is at the moment the READ is executed; after the World, every servo's firmware
  (:meth:`~hal.virtual.servo.VirtualServo.advance`: overload, heat) is advanced by the same step.
- :meth:`VirtualBus.call_at` runs an action when the clock reaches a given time; the clock stops
  there (World and servos included) before it goes on, so timed faults happen on time.

Fault injection hooks in through :attr:`VirtualBus.reply_filter`: it sees every
:class:`ScheduledReply` before it goes on the wire and returns it unchanged, a changed copy
(corrupted bytes, a later start) or None (dropped).
"""

from __future__ import annotations

import bisect
import heapq
import itertools
import logging
from collections.abc import Callable
from dataclasses import dataclass

from hal.virtual.joint_model import World
from hal.virtual.protocol1 import (
    BROADCAST_ID,
    BULK_READ,
    InstructionParser,
    ParsedPacket,
    bulk_read_entries,
)
from hal.virtual.servo import VirtualServo, baud_matches

__all__ = ["BITS_PER_BYTE", "ReplyFilter", "ScheduledReply", "VirtualBus", "byte_time"]

_log = logging.getLogger(__name__)

BITS_PER_BYTE = 10
_EPSILON = 1e-12  # s: tolerance when comparing simulated times


def byte_time(baudrate: float) -> float:
    """Seconds one byte occupies the wire at ``baudrate`` bps (8N1: 10 bits)."""
    return BITS_PER_BYTE / baudrate


@dataclass(frozen=True)
class ScheduledReply:
    """A status packet on its way: ``data`` from ``servo_id``, first byte starting at ``start``
    (simulated s), one byte every ``byte_seconds``."""

    servo_id: int
    data: bytes
    start: float
    byte_seconds: float

    @property
    def end(self) -> float:
        """Simulated time (s) at which the last byte has arrived."""
        return self.start + len(self.data) * self.byte_seconds


ReplyFilter = Callable[[ScheduledReply], ScheduledReply | None]


class VirtualBus:
    """Virtual servos sharing one bus, the clock they share, and the World that moves them."""

    def __init__(self, servos: list[VirtualServo], world: World | None = None) -> None:
        self.servos: list[VirtualServo] = list(servos)
        self.world = world
        self.reply_filter: ReplyFilter | None = None
        self._now = 0.0
        self._parser = InstructionParser()
        self._parser_baudrate: int | None = None
        self._fed = 0  # bytes fed to the parser so far
        self._incoming: list[tuple[float, int, int]] = []  # (arrival s, sequence, byte)
        self._sequence = 0
        self._timers: list[tuple[float, int, Callable[[], None]]] = []  # heap: (due s, n, action)
        self._timer_count = itertools.count()

    @property
    def now(self) -> float:
        """The simulated clock (s)."""
        return self._now

    def servo(self, servo_id: int) -> VirtualServo:
        """The servo whose ID register is ``servo_id`` now."""
        for candidate in self.servos:
            if candidate.servo_id == servo_id:
                return candidate
        raise KeyError(f"no virtual servo with ID {servo_id} on this bus")

    def set_supply_voltage(self, volts: float) -> None:
        """Set the supply voltage (V) of every servo on the bus (they share the power lines)."""
        for servo in self.servos:
            servo.set_supply_voltage(volts)

    def call_at(self, moment: float, action: Callable[[], None]) -> None:
        """Run ``action`` when the simulated clock reaches ``moment`` (s); now if it has already.

        Actions due at the same moment run in the order they were scheduled.
        """
        if moment <= self._now:
            action()
            return
        heapq.heappush(self._timers, (moment, next(self._timer_count), action))

    # -- the wire ----------------------------------------------------------------------------

    def write(self, data: bytes, baudrate: int) -> None:
        """Send ``data`` at ``baudrate`` bps from ``now``; execute every packet it completes."""
        if baudrate <= 0:
            raise ValueError(f"baud rate must be positive, got {baudrate}")
        if baudrate != self._parser_baudrate:
            self._parser.reset()
            self._parser_baudrate = baudrate
        seconds = byte_time(baudrate)
        start, base = self._now, self._fed
        self._fed += len(data)
        for parsed in self._parser.feed(bytes(data)):
            self._advance_to(start + max(parsed.end - base, 0) * seconds)
            self._deliver(parsed, baudrate)
        self._advance_to(start + len(data) * seconds)

    def read(self, max_bytes: int) -> bytes:
        """Up to ``max_bytes`` reply bytes that have arrived by ``now``, oldest first."""
        count = 0
        while (
            count < min(max_bytes, len(self._incoming))
            and self._incoming[count][0] <= self._now + _EPSILON
        ):
            count += 1
        taken = bytes(entry[2] for entry in self._incoming[:count])
        del self._incoming[:count]
        return taken

    def available(self) -> int:
        """How many reply bytes have arrived and wait to be read."""
        return bisect.bisect_right(self._incoming, (self._now + _EPSILON, 2**63, 0))

    def clear(self) -> None:
        """Drop the reply bytes that have arrived (bytes still in flight stay)."""
        del self._incoming[: self.available()]

    def pending(self) -> bool:
        """Whether any reply byte is waiting to be read or still in flight."""
        return bool(self._incoming)

    def next_arrival(self) -> float | None:
        """Simulated time (s) of the oldest unread reply byte, or None."""
        return self._incoming[0][0] if self._incoming else None

    def arrival_of(self, count: int) -> float | None:
        """Simulated time (s) by which ``count`` unread reply bytes will have arrived (or all
        of them, if fewer are in flight); None if none are."""
        if not self._incoming or count <= 0:
            return None
        return self._incoming[min(count, len(self._incoming)) - 1][0]

    def wait(self, seconds: float) -> None:
        """Let ``seconds`` of simulated time pass (the World moves with it)."""
        if seconds > 0:
            self._advance_to(self._now + seconds)

    # -- internals ---------------------------------------------------------------------------

    def _advance_to(self, moment: float) -> None:
        while self._timers and self._timers[0][0] <= moment:
            due, _, action = heapq.heappop(self._timers)
            self._step_to(due)
            action()
        self._step_to(moment)

    def _step_to(self, moment: float) -> None:
        """Move the clock to ``moment``: the World first, then every servo's firmware."""
        if moment <= self._now:
            return
        seconds = moment - self._now
        if self.world is not None:
            self.world.advance(seconds)
        self._now = moment
        for servo in self.servos:
            servo.advance(seconds)

    def _deliver(self, parsed: ParsedPacket, baudrate: int) -> None:
        target = parsed.packet.servo_id
        replies: dict[int, tuple[VirtualServo, int, bytes]] = {}
        for servo in self.servos:
            servo_baud, servo_id = servo.baudrate, servo.servo_id
            if not baud_matches(servo_baud, baudrate):
                continue
            if target not in (servo_id, BROADCAST_ID):
                continue
            reply = servo.handle(parsed, self._now)
            if reply is not None:
                replies.setdefault(servo_id, (servo, servo_baud, reply))
                if target != BROADCAST_ID:
                    self._schedule(servo_id, reply, self._now + servo.return_delay, servo_baud)
        if parsed.checksum_ok and target == BROADCAST_ID and parsed.packet.instruction == BULK_READ:
            self._schedule_bulk_read(parsed, replies)

    def _schedule_bulk_read(
        self, parsed: ParsedPacket, replies: dict[int, tuple[VirtualServo, int, bytes]]
    ) -> None:
        moment = self._now
        for entry in bulk_read_entries(parsed.packet.params) or ():
            if entry.servo_id not in replies:
                break
            servo, servo_baud, reply = replies[entry.servo_id]
            moment = self._schedule(entry.servo_id, reply, moment + servo.return_delay, servo_baud)

    def _schedule(self, servo_id: int, data: bytes, start: float, baudrate: int) -> float:
        """Queue a reply; returns when its last byte would arrive (before any filter)."""
        scheduled = ScheduledReply(servo_id, data, start, byte_time(baudrate))
        end = scheduled.end
        if self.reply_filter is not None:
            filtered = self.reply_filter(scheduled)
            if filtered is None:
                _log.debug("reply from servo %d dropped by the reply filter", servo_id)
                return end
            scheduled = filtered
        for index, value in enumerate(scheduled.data):
            arrival = scheduled.start + (index + 1) * scheduled.byte_seconds
            bisect.insort(self._incoming, (arrival, self._sequence, value))
            self._sequence += 1
        return end
