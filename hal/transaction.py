"""Bus transactions: the engine that runs them, their status reply, the failures worth a retry,
the port's lock, and what a vanished device raises.

:class:`Transactions` (the base of :class:`hal.bus.Bus`) runs every transaction inside the one
lock of its port (shared by every ``Bus`` on that port object: the SDK is not thread-safe),
retries what :class:`RetryableError` marks, counts the outcomes by :data:`BUS_FAULT_KINDS`, and
maps failures and error bytes to typed errors; the protocol's :class:`~hal.wire.Wire` gives the
packet layout. The rules are in :mod:`hal.bus`.
"""

from __future__ import annotations

import logging
import threading
import weakref
from collections.abc import Callable, Sequence
from typing import Any, NamedTuple, TypeVar

from dynamixel_sdk import PortHandler
from dynamixel_sdk.robotis_def import (
    COMM_PORT_BUSY,
    COMM_RX_CORRUPT,
    COMM_RX_TIMEOUT,
    COMM_SUCCESS,
    COMM_TX_ERROR,
)

from hal.errors import (
    BusError,
    BusTimeoutError,
    ChecksumError,
    NotConnectedError,
    ProtocolError,
    ServoError,
)
from hal.protocol1 import BROADCAST_ID, PING, READ
from hal.wire import HARDWARE_ERROR_STATUS_ADDRESS, wire_for

__all__ = [
    "BUS_FAULT_KINDS",
    "PORT_FAILURES",
    "RetryableError",
    "StatusReply",
    "Transactions",
    "lock_for",
]

logger = logging.getLogger("hal.bus")

_T = TypeVar("_T")


def _port_failures() -> tuple[type[Exception], ...]:
    try:
        import termios  # POSIX only; on Windows a vanished port raises an OSError
    except ImportError:
        return (OSError,)
    return (OSError, termios.error)


PORT_FAILURES: tuple[type[Exception], ...] = _port_failures()
"""What a vanished device makes the serial port raise: pyserial's SerialException (an OSError),
or (on POSIX) termios.error from flushing a pty whose far end has gone."""

BUS_FAULT_KINDS = ("timeout", "corrupt", "recovered", "gave_up")
"""The keys of :attr:`Bus.fault_counts`."""


class StatusReply(NamedTuple):
    """The parameters and the raw error byte of one status packet."""

    data: bytes
    error: int


_LOCKS: weakref.WeakKeyDictionary[Any, threading.Lock] = weakref.WeakKeyDictionary()
_LOCKS_GUARD = threading.Lock()


def lock_for(port: Any) -> threading.Lock:
    """The one lock of ``port``, created on first use."""
    with _LOCKS_GUARD:
        lock = _LOCKS.get(port)
        if lock is None:
            lock = threading.Lock()
            _LOCKS[port] = lock
        return lock


class RetryableError(Exception):
    """One attempt failed in a way worth retrying (timeout or corrupt reply).

    ``rxpacket`` is what arrived (to tell a checksum mismatch from a truncated packet), ``detail``
    says what was wrong with a packet the SDK accepted, ``servo_id`` names the servo that failed
    when it is not the transaction's first one (bulk read).
    """

    def __init__(
        self,
        result: int,
        rxpacket: Sequence[int] | None = None,
        detail: str = "",
        servo_id: int | None = None,
    ) -> None:
        super().__init__(detail)
        self.result = result
        self.rxpacket = rxpacket
        self.detail = detail
        self.servo_id = servo_id


class Transactions:
    """The transaction engine of a bus on ``port`` speaking ``protocol`` (see the module
    docstring); :class:`hal.bus.Bus` adds the instructions."""

    def __init__(self, port: PortHandler, *, retries: int, protocol: float) -> None:
        if retries < 1:
            raise ValueError(f"retries must be at least 1, got {retries}")
        self._port = port
        self._wire = wire_for(protocol)
        self._ph = self._wire.handler
        self._lock = lock_for(port)
        self.retries = retries
        self.fault_counts: dict[str, int] = dict.fromkeys(BUS_FAULT_KINDS, 0)
        """Failed attempts by cause, recovered and abandoned transactions (:mod:`hal.bus`)."""
        self._unanswered_writes: set[int] = set()  # IDs at Status Return Level 0 or 1
        self._lost: str | None = None  # why the port stopped working, once it has

    @property
    def protocol(self) -> float:
        """The protocol the bus speaks (1.0 or 2.0)."""
        return self._wire.protocol

    @property
    def port_name(self) -> str:
        return str(self._port.getPortName())

    @property
    def baudrate(self) -> int:
        """The port's current baud rate in bps."""
        return int(self._port.getBaudRate())

    def _describe(self, servo_id: int) -> str:
        protocol = f", Protocol {self.protocol:.1f}" if self.protocol != 1.0 else ""
        return f"servo {servo_id} at {self.baudrate} bps{protocol} on {self.port_name}"

    def _attempts(self, what: str, servo_id: int, attempt: Callable[[], _T], tries: int) -> _T:
        """Try ``attempt`` ``tries`` times, locked; map the last failure to an error."""
        with self._lock:
            if not self._port.is_open:
                raise NotConnectedError(f"{self.port_name} is closed; open a new Bus")
            if self._lost is not None:
                raise NotConnectedError(self._lost)
            failure: RetryableError | None = None
            for number in range(1, tries + 1):
                try:
                    if number > 1:
                        self._resynchronise()
                    result = attempt()
                except PORT_FAILURES as error:  # the device itself failed: unplugged?
                    self._port.is_using = False
                    self._lost = (
                        f"{self.port_name} stopped working during {what} ({error}): was the "
                        "adapter unplugged or the cable pulled? Once it is back, open the bus again"
                    )
                    raise NotConnectedError(self._lost) from error
                except RetryableError as retry:
                    failure = retry
                    cause = "timeout" if retry.result == COMM_RX_TIMEOUT else "corrupt"
                    self.fault_counts[cause] += 1
                    logger.debug(
                        "%s %s: attempt %d/%d failed: %s %s",
                        what,
                        self._describe(servo_id),
                        number,
                        tries,
                        self._ph.getTxRxResult(retry.result),
                        retry.detail,
                    )
                    continue
                if failure is not None:
                    self.fault_counts["recovered"] += 1
                return result
            assert failure is not None
            self.fault_counts["gave_up"] += 1
            raise self._failure_error(what, servo_id, failure, tries)

    def _resynchronise(self) -> None:
        """Let the last packet timeout run out, discarding reply bytes, then clear the input."""
        port = self._port
        while not port.isPacketTimeout():
            port.readPort(max(port.getBytesAvailable(), 1))
        port.clearPort()

    def _failure_error(
        self, what: str, servo_id: int, failure: RetryableError, tries: int
    ) -> BusError:
        plural = "try" if tries == 1 else "tries"
        where = self._describe(servo_id if failure.servo_id is None else failure.servo_id)
        if failure.result == COMM_RX_TIMEOUT:
            return BusTimeoutError(
                f"no status packet from {where} after {tries} {plural} ({what}): check the "
                "servo's ID, its baud rate and its power and cable"
            )
        bad_checksum = not failure.detail and self._wire.is_complete(failure.rxpacket)
        if bad_checksum:
            problem = "checksum mismatch"
        else:
            problem = failure.detail or "truncated or malformed status packet"
        message = (
            f"corrupt reply from {where} after {tries} {plural} ({what}): {problem}; "
            "check cabling and termination, and that only one program uses the port"
        )
        return ChecksumError(message) if bad_checksum else ProtocolError(message)

    def _check_result(self, what: str, result: int, rxpacket: Sequence[int] | None = None) -> None:
        """Raise RetryableError for a retryable result, a BusError for any other failure."""
        if result == COMM_SUCCESS:
            return
        if result in (COMM_RX_TIMEOUT, COMM_RX_CORRUPT):
            raise RetryableError(result, rxpacket)
        if result == COMM_PORT_BUSY:
            raise BusError(f"{what}: {self.port_name} is busy (used outside this Bus?)")
        if result == COMM_TX_ERROR:
            raise ProtocolError(f"{what}: instruction packet longer than the SDK's 250 bytes")
        raise BusError(f"{what} on {self.port_name}: {self._ph.getTxRxResult(result)}")

    def _exchange(
        self, what: str, servo_id: int, instruction: int, params: Sequence[int]
    ) -> StatusReply:
        """One instruction packet and its status packet (none for broadcast, nor for a write to
        a servo whose Status Return Level leaves writes unanswered). Lock held."""
        txpacket = self._wire.instruction_packet(servo_id, instruction, params)
        if instruction not in (PING, READ) and servo_id in self._unanswered_writes:
            result = self._ph.txPacket(self._port, txpacket)
            self._port.is_using = False  # as the SDK's own write-only calls do after txPacket
            self._check_result(what, result)
            return StatusReply(b"", 0)
        rxpacket, result, _ = self._ph.txRxPacket(self._port, txpacket)
        self._check_result(what, result, rxpacket)
        if servo_id == BROADCAST_ID:
            return StatusReply(b"", 0)
        error, data = self._wire.status(rxpacket)
        return StatusReply(data, error)

    def _receive(self, servo_id: int, length: int) -> StatusReply:
        """The next status packet from ``servo_id`` carrying ``length`` data bytes. Lock held.

        Packets from other IDs are skipped, as the SDK's ``readRx`` does.
        """
        wire = self._wire
        while True:
            rxpacket, result = wire.receive(self._port)
            if result != COMM_SUCCESS:
                raise RetryableError(result, rxpacket, servo_id=servo_id)
            if wire.sender(rxpacket) == servo_id:
                break
        error, data = wire.status(rxpacket)
        if error == 0 and len(data) != length:
            raise RetryableError(
                COMM_RX_CORRUPT,
                detail=f"expected {length} data bytes, got {len(data)}",
                servo_id=servo_id,
            )
        return StatusReply(data, error)

    def servo_error(self, servo_id: int, error: int, what: str) -> ServoError:
        """The exception of a non-zero error byte from ``servo_id`` during ``what``; a 2.0
        hardware alert alone is explained by a READ of Hardware Error Status (left unexplained
        if that read fails). Call it without the port's lock held."""
        hardware_status = None
        if self._wire.needs_hardware_status(error):
            try:
                reply = self._request(
                    servo_id,
                    READ,
                    self._wire.read_params(HARDWARE_ERROR_STATUS_ADDRESS, 1),
                    reply_length=1,
                    raise_errors=False,
                )
                hardware_status = reply.data[0] if reply.data else None
            except BusError as failure:
                logger.info("reading Hardware Error Status of servo %d: %s", servo_id, failure)
        return self._wire.servo_error(servo_id, error, what, hardware_status)

    def _receive_fast(self, ids: list[int], length: int) -> dict[int, StatusReply]:
        """The one fast status packet answering a FAST_SYNC_READ of ``ids`` (``length`` data
        bytes each), split per servo; each segment's ID and length checked. Lock held."""
        rxpacket, result = self._wire.receive_fast(self._port)
        if result != COMM_SUCCESS:  # name the first servo whose block did not arrive whole
            arrived = max(len(rxpacket or []) - 8, 0) // (length + 4)
            raise RetryableError(result, rxpacket, servo_id=ids[min(arrived, len(ids) - 1)])
        segments = self._wire.fast_segments(rxpacket, length, len(ids))
        if segments is None or [servo_id for servo_id, _, _ in segments] != ids:
            raise RetryableError(
                COMM_RX_CORRUPT,
                rxpacket,
                detail=f"a fast status packet that is not {len(ids)} blocks of {length} bytes",
                servo_id=ids[0],
            )
        return {servo_id: StatusReply(data, error) for servo_id, error, data in segments}

    def _request(
        self,
        servo_id: int,
        instruction: int,
        params: Sequence[int],
        *,
        tries: int | None = None,
        reply_length: int = 0,
        raise_errors: bool = True,
    ) -> StatusReply:
        """A transaction with retries; checks the error byte and the reply's parameter count."""
        what = self._wire.instruction_names[instruction]

        def attempt() -> StatusReply:
            reply = self._exchange(what, servo_id, instruction, params)
            if servo_id != BROADCAST_ID and reply.error == 0 and len(reply.data) != reply_length:
                raise RetryableError(
                    COMM_RX_CORRUPT,
                    detail=f"expected {reply_length} data bytes, got {len(reply.data)}",
                )
            return reply

        if instruction not in (PING, READ) and servo_id in self._unanswered_writes:
            tries = 1  # nothing comes back, so nothing tells a lost packet from a taken one
        reply = self._attempts(what, servo_id, attempt, self.retries if tries is None else tries)
        if raise_errors and reply.error:
            raise self.servo_error(servo_id, reply.error, what)
        return reply
