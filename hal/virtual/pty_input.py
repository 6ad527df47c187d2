"""The bytes a client writes to the pty, as a USB adapter's transmit buffer holds them.

The server takes what the client writes off the pty at once (up to :data:`BACKLOG_BYTES`), so a
client's writes never wait for the simulation, and puts it on the bus as fast as the clock mode
allows (:mod:`hal.virtual.pty_server`). A new session drops the bytes the bus has not taken
yet: the server sees a client close the port (it keeps no descriptor of the pty's slave side
open, so reads fail with EIO once the bytes written before the close have been read), and, with
the pty in packet mode (``TIOCPKT``), a client flush its queues (``tcflush``; pyserial flushes
its input on every open, so does the dynamixel_sdk's ``PortHandler``). So a client that flooded
the port without reading and closed it leaves no backlog to the next client, as an adapter whose
close drained its buffer. The dropped bytes are counted in :attr:`ClientInput.discarded_bytes`.
What the old client wrote after the server last read the pty (the server reads it between
pieces of at most a few hundred bytes) still reaches the bus after the new client's open.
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
_FLUSHES = termios.TIOCPKT_FLUSHREAD | termios.TIOCPKT_FLUSHWRITE


class ClientInput:
    """The client's bytes waiting for the bus, read from a pty master ``fd`` (non-blocking)."""

    def __init__(self, fd: int) -> None:
        self._fd = fd
        fcntl.ioctl(fd, termios.TIOCPKT, struct.pack("i", 1))  # flushes show as status bytes
        self._backlog = bytearray()
        self.connected = False
        """Whether a client has the pty open (as of the last :meth:`fill`)."""
        self.discarded_bytes = 0
        """Bytes a client wrote and closed the port on before the bus took them."""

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
            elif chunk[0] & _FLUSHES:
                self._drop()

    def take(self, max_bytes: int) -> bytes:
        """Up to ``max_bytes`` of the oldest waiting bytes, removed from the backlog."""
        taken = bytes(self._backlog[:max_bytes])
        del self._backlog[:max_bytes]
        return taken

    def _closed(self) -> None:
        """No client has the pty open: what the last one left unsent is gone with it."""
        self.connected = False
        self._drop()

    def _drop(self) -> None:
        self.discarded_bytes += len(self._backlog)
        self._backlog.clear()
