"""The bytes a client writes to the pty, as a USB adapter's transmit buffer holds them.

The server takes what the client writes off the pty at once (up to :data:`BACKLOG_BYTES`), so a
client's writes never wait for the simulation, and puts it on the bus as fast as the clock mode
allows (:mod:`hal.virtual.pty_server`). What the bus has not taken is dropped when the session it
belongs to is over, so a client that flooded the port without reading leaves no backlog to the
next exchange, as an adapter whose close drained its buffer:

- when a client closes the port: the server keeps no descriptor of the pty's slave side open, so
  reads fail with EIO once the bytes written before the close have been read;
- when a client flushes its output (``tcflush(TCOFLUSH)``), as on an adapter;
- when a client flushes its input (pyserial on every open, the dynamixel_sdk before every
  transaction; the pty runs in packet mode, ``TIOCPKT``, so the server sees it) for the second
  time since the bytes came: the client has begun two new exchanges since it wrote them. The
  bytes written since its previous flush (a SYNC_WRITE just before the next transaction, say)
  stay.

The dropped bytes are counted in :attr:`ClientInput.discarded_bytes`. What a flooding client
wrote after the server last read the pty still reaches the bus after the next client opens.
"""

from __future__ import annotations

import errno
import fcntl
import os
import struct
import termios

__all__ = ["BACKLOG_BYTES", "ClientInput"]

BACKLOG_BYTES = 1 << 20
"""Most bytes held for the bus (about 10 s of wire at 1 Mbps); past that the client's writes
wait, as on a full adapter."""

_READ_SIZE = 1 << 16


class ClientInput:
    """The client's bytes waiting for the bus, read from a pty master ``fd`` (non-blocking)."""

    def __init__(self, fd: int) -> None:
        self._fd = fd
        fcntl.ioctl(fd, termios.TIOCPKT, struct.pack("i", 1))  # flushes show as status bytes
        self._backlog = bytearray()
        self._since_flush = 0  # bytes at the backlog's end that came after the last input flush
        self.connected = False
        """Whether a client has the pty open (as of the last :meth:`fill`)."""
        self.discarded_bytes = 0
        """Bytes a client wrote and closed the port on before the bus took them."""
        self.input_flushes = 0
        """How many times a client has flushed its input (its receive queue) so far."""

    @property
    def has_room(self) -> bool:
        """Whether the backlog takes more bytes (else the client's writes wait)."""
        return len(self._backlog) < BACKLOG_BYTES

    def __len__(self) -> int:
        """Bytes waiting for the bus."""
        return len(self._backlog)

    def fill(self) -> None:
        """Take everything the client has written, up to the backlog's room."""
        while self.has_room:
            try:
                chunk = os.read(self._fd, _READ_SIZE)
            except (BlockingIOError, InterruptedError):
                self.connected = True
                return
            except OSError as error:
                if error.errno != errno.EIO:
                    raise
                self._closed()
                return
            if not chunk:
                self._closed()
                return
            self.connected = True
            if chunk[0] == termios.TIOCPKT_DATA:
                self._backlog += memoryview(chunk)[1:]
                self._since_flush += len(chunk) - 1
            elif chunk[0] & termios.TIOCPKT_FLUSHWRITE:
                self._drop()
            elif chunk[0] & termios.TIOCPKT_FLUSHREAD:
                self.input_flushes += 1
                stale = len(self._backlog) - self._since_flush
                self.discarded_bytes += stale
                del self._backlog[:stale]
                self._since_flush = 0

    def take(self, max_bytes: int) -> bytes:
        """Up to ``max_bytes`` of the oldest waiting bytes, removed from the backlog."""
        taken = bytes(self._backlog[:max_bytes])
        del self._backlog[:max_bytes]
        self._since_flush = min(self._since_flush, len(self._backlog))
        return taken

    def _closed(self) -> None:
        """No client has the pty open: what the last one left unsent is gone with it."""
        self.connected = False
        self._drop()

    def _drop(self) -> None:
        self.discarded_bytes += len(self._backlog)
        self._backlog.clear()
        self._since_flush = 0
