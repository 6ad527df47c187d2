"""The Dynamixel bus (Protocol 1.0 or 2.0): one port, one lock, typed errors, bounded retries.

:class:`Bus` drives a ``dynamixel_sdk`` ``PortHandler`` (a real serial port or the virtual port of
``hal.ports``) through the SDK's packet handler of its protocol (:mod:`hal.wire` keeps what differs
between them: packet layout, status parsing, the error byte). Registers are addressed by name
through a :class:`~hal.control_table.ControlTable`; values are register units (ticks, 0.114 rpm,
...).

Rules every transaction follows:

- It runs inside the port's ``threading.Lock`` (one lock per port object, shared by every ``Bus``
  built on it: the SDK itself is not thread-safe).
- ``comm_result`` is checked before any returned data is used.
- A missing (timeout) or corrupted (bad checksum, truncated, wrong length) status packet is retried
  up to ``retries`` attempts in total. Before each new attempt the bus re-synchronises: it lets
  the failed attempt's packet timeout run out, discarding whatever arrives meanwhile (the rest
  of a bulk read's reply chain after a corrupt reply is still on the wire), then clears the
  port's input, so that a late or partial reply cannot be mistaken for the next one. Error bits
  set by the servo are never retried: the servo answered, and said no.
- Every failed attempt is counted in :attr:`Bus.fault_counts` (``timeout``, ``corrupt``), as is
  every transaction that succeeded only after a retry (``recovered``) and every one that ran out
  of attempts (``gave_up``), so a long run can report the faults it rode through.
- Results map to typed errors: :class:`~hal.errors.BusTimeoutError`,
  :class:`~hal.errors.ChecksumError` / :class:`~hal.errors.ProtocolError`, and the wire's
  exception for a non-zero error byte (on 2.0 a hardware alert alone is explained by one READ of
  Hardware Error Status).
- Group reads: BULK_READ on 1.0 (the request is sent with ``bulkReadTx`` because
  ``GroupBulkRead.txPacket`` of dynamixel-sdk 4.1.0 passes it a fourth argument); on 2.0 SYNC_READ
  when every servo is asked for the same block, else BULK_READ. The replies are read one by one,
  each checked for its length before use (``GroupSyncRead.getData`` of 4.1.0 raises IndexError on
  a short status packet).
- A write of a value outside the register's valid range, or to a read-only register, is refused
  before anything is sent (:class:`~hal.errors.RegisterAccessError`), as is a sync write to
  servos whose models put the register at different addresses.

ACTION and FACTORY_RESET are not retried: repeating them after a lost reply would not be harmless.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping, Sequence

from dynamixel_sdk import GroupSyncWrite, PortHandler

from hal.baud import SUPPORTED_BAUDRATES
from hal.control_table import ControlTable
from hal.errors import (
    BusTimeoutError,
    NotConnectedError,
    ProtocolError,
    StatusReturnLevelError,
)
from hal.ports import open_port
from hal.protocol1 import ACTION, BROADCAST_ID, FACTORY_RESET, PING, READ, REG_WRITE, WRITE
from hal.protocol2 import ALERT_BIT, REBOOT
from hal.registers import (
    decode_registers,
    decode_value,
    encode_value,
    group_register,
    layout,
    span,
)
from hal.transaction import PORT_FAILURES, StatusReply, Transactions

__all__ = ["BROADCAST_ID", "Bus", "check_unicast"]

logger = logging.getLogger(__name__)


_MODEL_NUMBER_ADDRESS = 0


class Bus(Transactions):
    """A Dynamixel bus on one port, speaking ``protocol`` (1.0 or 2.0).

    ``port`` is a ``dynamixel_sdk`` ``PortHandler`` (real or virtual); the bus opens it at
    ``baudrate`` (bps) if it is not open at that rate already. ``retries`` is the number of
    attempts in total for a transaction whose reply times out or arrives corrupted (1: no retry).
    """

    def __init__(
        self,
        port: PortHandler,
        baudrate: int,
        *,
        retries: int = 3,
        protocol: float = 1.0,
        fast_sync_read: bool = False,
    ) -> None:
        super().__init__(port, retries=retries, protocol=protocol)
        if fast_sync_read and protocol != 2.0:
            raise ValueError("FAST_SYNC_READ is a Protocol 2.0 instruction")
        self.fast_sync_read = fast_sync_read
        """Group reads that would be SYNC_READ are FAST_SYNC_READ (opt-in: the servos need
        recent firmware)."""
        with self._lock:
            if not port.is_open or port.getBaudRate() != baudrate:
                self._set_baudrate(baudrate)

    @classmethod
    def open(
        cls,
        port: str,
        baudrate: int,
        *,
        retries: int = 3,
        protocol: float = 1.0,
        fast_sync_read: bool = False,
    ) -> Bus:
        """Open the port string ``port`` at ``baudrate`` bps: a device path such as
        ``/dev/ttyUSB0``, or a registered scheme such as ``sim:nicu`` (:mod:`hal.ports`).

        Raises :class:`~hal.errors.NotConnectedError` saying what is wrong if it cannot be opened.
        """
        opened = open_port(port, baudrate)
        return cls(
            opened, baudrate, retries=retries, protocol=protocol, fast_sync_read=fast_sync_read
        )

    # -- port --------------------------------------------------------------------------------

    @property
    def port(self) -> PortHandler:
        """The underlying ``dynamixel_sdk`` port handler."""
        return self._port

    def set_baudrate(self, baudrate: int) -> None:
        """Change the port's baud rate (bps); a serial port takes the rates of
        :data:`hal.baud.SUPPORTED_BAUDRATES`."""
        with self._lock:
            self._set_baudrate(baudrate)

    def _set_baudrate(self, baudrate: int) -> None:
        name = self._port.getPortName()
        try:
            ok = self._port.setBaudRate(baudrate)
        except OSError as error:  # serial.SerialException is an OSError
            raise NotConnectedError(f"cannot open {name} at {baudrate} bps: {error}") from error
        if not ok:
            raise NotConnectedError(
                f"{name} cannot be set to {baudrate} bps; dynamixel_sdk's serial port supports "
                f"{', '.join(map(str, SUPPORTED_BAUDRATES))} bps"
            )

    def close(self) -> None:
        """Close the port. The bus must not be used afterwards."""
        with self._lock:
            if self._port.is_open:
                try:
                    self._port.closePort()
                except PORT_FAILURES as error:  # a vanished device: nothing left to close
                    logger.info("closing %s: %s", self.port_name, error)

    def __enter__(self) -> Bus:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    # -- instructions ------------------------------------------------------------------------

    def ping(self, servo_id: int, *, tries: int | None = None) -> int | None:
        """The Model Number of the servo at ``servo_id``, or None if nothing answers.

        Sends PING, then READ of Model Number (what ``dynamixel_sdk``'s ping does on 1.0, with
        the data checked; on 2.0 the PING reply carries the model number too, and the READ
        tells a servo at Status Return Level 0 from one that answers reads, as on 1.0). Error
        bits in the reply are logged, not raised: an overheated servo is still present.
        ``tries`` overrides the bus's retry count (``scan`` uses 1).
        """
        check_unicast(servo_id, "ping")
        ping_data = self._wire.ping_data_length
        try:
            reply = self._request(
                servo_id, PING, [], tries=tries, reply_length=ping_data, raise_errors=False
            )
        except BusTimeoutError:
            return None
        if reply.error:
            logger.warning(
                "%s answered PING with error byte 0x%02X", self._describe(servo_id), reply.error
            )
        try:
            data = self._request(
                servo_id,
                READ,
                self._wire.read_params(_MODEL_NUMBER_ADDRESS, 2),
                tries=tries,
                reply_length=2,
                raise_errors=False,
            ).data
        except BusTimeoutError as error:
            raise StatusReturnLevelError(
                f"{self._describe(servo_id)} answers PING but not READ: its Status Return "
                "Level is 0 (PING only), so nothing of it can be read; set it to 2"
            ) from error
        if len(data) != 2:  # a servo with error bits set may send no data
            where = self._describe(servo_id)
            raise ProtocolError(f"{where} answered PING but not its Model Number")
        return int.from_bytes(data, "little")

    def read_firmware_version(self, servo_id: int) -> int:
        """The Firmware Version register of the servo at ``servo_id``."""
        return self.read_block(servo_id, self._wire.firmware_address, 1)[0]

    def read_status(self, servo_id: int, address: int, length: int) -> StatusReply:
        """READ ``length`` bytes from ``address``; the error byte is returned, not raised."""
        check_unicast(servo_id, "read")
        return self._request(
            servo_id,
            READ,
            self._wire.read_params(address, length),
            reply_length=length,
            raise_errors=False,
        )

    def read_block(self, servo_id: int, address: int, length: int) -> bytes:
        """READ ``length`` raw bytes from ``address``; raises on error bits."""
        check_unicast(servo_id, "read")
        params = self._wire.read_params(address, length)
        return self._request(servo_id, READ, params, reply_length=length).data

    def read(self, servo_id: int, table: ControlTable, name: str) -> int:
        """The value of register ``name`` (register units; signed registers decoded)."""
        register = table[name]
        return decode_value(register, self.read_block(servo_id, register.address, register.size))

    def read_registers(
        self, servo_id: int, table: ControlTable, names: Sequence[str]
    ) -> dict[str, int]:
        """Several registers in one READ of the block that spans them."""
        start, length = span(table, names)
        return decode_registers(table, start, self.read_block(servo_id, start, length), names)

    def write(self, servo_id: int, table: ControlTable, name: str, value: int) -> None:
        """WRITE ``value`` (register units) to register ``name``; broadcast ID gets no reply.

        A write of Status Return Level also tells the bus whether later writes get a reply.
        """
        data = encode_value(table, name, value)
        self._request(servo_id, WRITE, self._wire.write_params(table[name].address, data))
        if name == "status_return_level":
            self.expect_status_return_level(servo_id, value)

    def expect_status_return_level(self, servo_id: int, level: int) -> None:
        """The servo's Status Return Level (0: PING only, 1: also READ, 2: every instruction):
        below 2 the bus sends writes to it without waiting for a status packet."""
        if level >= 2:
            self._unanswered_writes.discard(servo_id)
        else:
            self._unanswered_writes.add(servo_id)

    def reg_write(self, servo_id: int, table: ControlTable, name: str, value: int) -> None:
        """REG_WRITE: the servo stores the write and applies it on :meth:`action`."""
        data = encode_value(table, name, value)
        self._request(servo_id, REG_WRITE, self._wire.write_params(table[name].address, data))

    def action(self, servo_id: int = BROADCAST_ID) -> None:
        """ACTION: apply registered writes (broadcast by default). Not retried."""
        self._request(servo_id, ACTION, [], tries=1)

    def factory_reset(self, servo_id: int) -> None:
        """FACTORY_RESET one servo: EEPROM to factory values (ID 1, 57600 bps, Status Return
        Level 2; on 2.0 the option that resets everything). Not retried."""
        check_unicast(servo_id, "factory reset")
        params = self._wire.factory_reset_params
        self._request(servo_id, FACTORY_RESET, params, tries=1)
        self._unanswered_writes.discard(servo_id)

    def reboot(self, servo_id: int) -> None:
        """REBOOT one servo (Protocol 2.0): RAM to power-on values, a latched hardware error
        cleared. Not retried."""
        check_unicast(servo_id, "reboot")
        if self.protocol != 2.0:
            raise ValueError("REBOOT is a Protocol 2.0 instruction; power-cycle a 1.0 servo")
        reply = self._request(servo_id, REBOOT, [], tries=1, raise_errors=False)
        if reply.error & ~ALERT_BIT:  # the alert it answers with is what a reboot clears
            raise self.servo_error(servo_id, reply.error, "REBOOT")

    def sync_write(
        self,
        tables: ControlTable | Mapping[int, ControlTable],
        name: str,
        values: Mapping[int, int],
    ) -> None:
        """SYNC_WRITE register ``name`` of several servos in one broadcast packet (no reply).

        ``values`` maps servo IDs to register values; ``tables`` is each servo's control table by
        ID, or one table when every servo is that model. Each value is checked against its own
        servo's table. One packet carries one address and size, so servos whose models disagree on
        them are refused before anything is sent (:class:`~hal.errors.RegisterAccessError`).
        """
        if not values:
            return
        if isinstance(tables, ControlTable):
            register = tables[name]
            encoded = {sid: encode_value(tables, name, v) for sid, v in values.items()}
        else:
            missing = [servo_id for servo_id in values if servo_id not in tables]
            if missing:
                raise ValueError(f"sync write of {name}: no control table for servo(s) {missing}")
            own = {servo_id: tables[servo_id] for servo_id in values}
            register = group_register(own, name)
            encoded = {sid: encode_value(own[sid], name, v) for sid, v in values.items()}
        for servo_id in encoded:
            check_unicast(servo_id, "sync write")

        def attempt() -> None:
            group = GroupSyncWrite(self._port, self._ph, register.address, register.size)
            for servo_id, data in encoded.items():
                group.addParam(servo_id, list(data))
            self._check_result("SYNC_WRITE", group.txPacket())

        self._attempts("SYNC_WRITE", BROADCAST_ID, attempt, 1)

    def bulk_read(
        self, requests: Mapping[int, tuple[ControlTable, Sequence[str]]]
    ) -> dict[int, dict[str, int]]:
        """A group read: for each ``{id: (table, register names)}`` the values, in one
        transaction.

        Each servo is asked for the smallest block spanning its names in its own table (models
        need not agree on addresses). Protocol 1.0 sends BULK_READ; 2.0 sends SYNC_READ when
        every block is the same (FAST_SYNC_READ with :attr:`fast_sync_read`), else BULK_READ.
        Servos answer in request order; each reply is checked for its length. A non-zero error
        byte raises the servo's error.
        """
        if not requests:
            return {}
        layouts = {sid: layout(table, names) for sid, (table, names) in requests.items()}
        spans = {sid: (start, length) for sid, (start, length, _) in layouts.items()}
        for servo_id in spans:
            check_unicast(servo_id, "bulk read")
        first_id = next(iter(spans))
        what = self._wire.group_read_name(spans)
        fast = self.fast_sync_read and what == "SYNC_READ"
        if fast:
            what = "FAST_SYNC_READ"

        def attempt() -> dict[int, StatusReply]:
            self._check_result(what, self._wire.send_group_read(self._port, spans, fast=fast))
            if fast:
                return self._receive_fast(list(spans), next(iter(spans.values()))[1])
            return {sid: self._receive(sid, length) for sid, (_, length) in spans.items()}

        replies = self._attempts(what, first_id, attempt, self.retries)
        values: dict[int, dict[str, int]] = {}
        for servo_id, reply in replies.items():
            if reply.error:
                raise self.servo_error(servo_id, reply.error, what)
            start, length, fields = layouts[servo_id]
            data = reply.data
            if len(data) < length:  # cannot happen after _receive; decode_registers raises
                table, names = requests[servo_id]
                values[servo_id] = decode_registers(table, start, data, names)
                continue
            values[servo_id] = {
                name: int.from_bytes(data[offset:end], "little", signed=signed)
                for name, offset, end, signed in fields
            }
        return values


def check_unicast(servo_id: int, what: str) -> None:
    """Raise ValueError unless ``servo_id`` names one servo (0..253), for ``what``."""
    if not 0 <= servo_id < BROADCAST_ID:
        raise ValueError(f"{what} needs a servo ID in 0..253, got {servo_id}")
