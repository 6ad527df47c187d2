"""Serve a :class:`~hal.virtual.bus.VirtualBus` on a pseudo-terminal, like a USB-serial adapter.

Any client that opens :attr:`PtyServer.path` with pyserial (the real ``dynamixel_sdk.PortHandler``,
other Dynamixel libraries, a terminal) talks to the virtual servos. A pty has no baud rate, so the
server feeds the bus at the ``baudrate`` given to it (bps).

Clock modes:

- lockstep (default): simulated time advances with the traffic and with the client's pauses.
  When a request arrives after the client was silent, the clock first advances by that silence
  (a client's sleep between polls is an explicit wait, as ``VirtualBus.wait`` is in-process);
  then the request runs, the clock jumps to each reply byte's arrival and the reply is written
  out at once, so the client never waits for simulated delays. While a request is in flight the
  World moves only by wire and delay times. "At once" covers reply bytes that follow each other
  (and the request) with silences of at most :data:`LOCKSTEP_GAP_S` of simulated time; a reply
  that starts after a longer silence (a ``late=`` fault, delayed past the client's packet timeout)
  is held back and written when the client has waited that long in wall time, or earlier if the
  client sends again first (the clock then advances by the client's silence, as always). So a
  late reply is late over the pty too.
- realtime: the simulated clock follows the wall clock, the World advances in real time and reply
  bytes are written when they become due.

Whoever touches the bus while the server runs must hold :attr:`PtyServer.lock`.
"""

from __future__ import annotations

import logging
import os
import select
import threading
import time
import tty
from types import TracebackType

from hal.virtual.bus import VirtualBus

__all__ = ["LOCKSTEP_GAP_S", "PtyServer"]

_log = logging.getLogger(__name__)

_LOCKSTEP_POLL = 0.05  # s between checks for stop() when idle
_REALTIME_POLL = 0.001  # s: granularity of the simulated clock in realtime mode
_READ_CHUNK = 4096

LOCKSTEP_GAP_S = 0.01
"""Longest silence (simulated s) inside a reply stream that lockstep writes out at once; well
below the SDK's packet timeout (34 ms plus the transfer time)."""


class PtyServer:
    """A pseudo-terminal whose far end is a virtual bus. Use ``with PtyServer(bus) as server:``."""

    def __init__(self, bus: VirtualBus, baudrate: int = 1_000_000, realtime: bool = False) -> None:
        self.bus = bus
        self.baudrate = baudrate
        self.realtime = realtime
        self.lock = threading.Lock()
        self._master: int | None = None
        self._slave: int | None = None
        self._path: str | None = None
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    @property
    def path(self) -> str:
        """Device path of the pty slave (e.g. ``/dev/pts/3``), mode 0600."""
        if self._path is None:
            raise RuntimeError("the pty server is not started: call start() first")
        return self._path

    def start(self) -> None:
        """Open the pty and serve it from a daemon thread."""
        if self._thread is not None:
            raise RuntimeError("the pty server is already running")
        master, slave = os.openpty()
        os.fchmod(slave, 0o600)
        tty.setraw(slave)
        self._master, self._slave = master, slave
        self._path = os.ttyname(slave)
        self._stop = threading.Event()
        self._thread = threading.Thread(
            target=self.serve_forever, args=(self._stop,), name=f"pty-server {self._path}",
            daemon=True,
        )
        self._thread.start()
        _log.info("virtual bus served on %s at %d bps", self._path, self.baudrate)

    def stop(self) -> None:
        """Stop serving and close the pty."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join()
            self._thread = None
        for fd in (self._master, self._slave):
            if fd is not None:
                os.close(fd)
        self._master = self._slave = None
        self._path = None

    def __enter__(self) -> PtyServer:
        self.start()
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self.stop()

    def serve_forever(self, stop_event: threading.Event) -> None:
        """Serve until ``stop_event`` is set (start() runs this in a thread)."""
        master = self._master
        if master is None:
            raise RuntimeError("the pty is not open: call start()")
        wall_start, sim_start = time.monotonic(), self.bus.now
        accounted = wall_start  # lockstep: wall time up to which silence has become sim time
        while not stop_event.is_set():
            readable, _, _ = select.select([master], [], [], self._poll_timeout())
            with self.lock:
                data = os.read(master, _READ_CHUNK) if readable else b""
                if self.realtime:
                    if data:
                        self.bus.write(data, self.baudrate)
                    self.bus.wait(sim_start + time.monotonic() - wall_start - self.bus.now)
                    reply = self.bus.read(_READ_CHUNK)
                else:
                    reply = b""
                    if data or self.bus.pending():
                        now = time.monotonic()
                        self.bus.wait(now - accounted)  # the client's silence passes
                        accounted = now
                        if data:
                            self.bus.write(data, self.baudrate)
                        reply = self._run_replies()
            _write_all(master, reply)
            if reply or data:
                accounted = time.monotonic()

    def _poll_timeout(self) -> float:
        with self.lock:
            arrival = self.bus.next_arrival()
            now = self.bus.now
        if not self.realtime:  # a held reply is due after that much of the client's silence
            return _LOCKSTEP_POLL if arrival is None else max(0.0, min(arrival - now,
                                                                        _LOCKSTEP_POLL))
        if arrival is None:
            return _REALTIME_POLL
        return max(0.0, min(arrival - now, _REALTIME_POLL))

    def _run_replies(self) -> bytes:
        """Lockstep: advance the clock through the reply bytes that follow without a silence
        longer than :data:`LOCKSTEP_GAP_S`; return them (later ones stay in flight)."""
        reply = bytearray(self.bus.read(_READ_CHUNK))
        arrival = self.bus.next_arrival()
        while arrival is not None and arrival - self.bus.now <= LOCKSTEP_GAP_S:
            self.bus.wait(arrival - self.bus.now)
            reply += self.bus.read(_READ_CHUNK)
            arrival = self.bus.next_arrival()
        return bytes(reply)


def _write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        written = os.write(fd, view)
        view = view[written:]
