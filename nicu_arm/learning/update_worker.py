"""A second process that makes a learner's network updates while the first goes on moving the arm.

On two cores the update of one sample (~0.5 ms for the ``default`` method's two 64 x 64 networks)
can run while the arm makes the next move, whenever that move does not depend on the update (the
``default`` method's moves never do: a goal path commands with the network one update behind).
:class:`UpdateWorker` forks a process that shares the
networks' parameters, Adam's moments and step counts with this one (an anonymous shared memory
map, so both see the same numbers) and runs a step function on the minibatches it is handed. The
result is the same as updating in-process, bit for bit: the same function runs on the same
arrays, only elsewhere. Whoever reads or writes the networks first calls :meth:`wait`.

Handing over takes a pipe message each way. A process blocked on a pipe takes about 0.1 ms to wake
on a virtual machine (its CPU sleeps), as long as a fifth of an update, so each side first polls
its pipe for up to :data:`POLL_BEFORE_BLOCKING_S` before it blocks: while the arm babbles, an
update is handed over about every 1.5 ms and the worker is awake to take it.

Both processes keep BLAS to one thread while the worker runs (``threadpoolctl``): the networks'
matrices are small, and BLAS threads that wait spinning for their next call took the core the
other process needed (a 10,000-sample babble ran about 0.7 s longer with OpenBLAS' default two).

The worker is a helper process (:mod:`nicu_arm.learning.helper_process`: forked, deaf to Ctrl-C,
gone with its pipe); :func:`worker_available` says whether it can run here (``fork`` and two
CPUs).
"""

from __future__ import annotations

import mmap
import os
import select
import struct
import time
import traceback
from collections.abc import Callable, Sequence
from multiprocessing.connection import Connection

import numpy as np
from threadpoolctl import threadpool_limits

from nicu_arm.learning.helper_process import fork_available, start_helper
from nicu_arm.learning.mlp import Adam

__all__ = ["POLL_BEFORE_BLOCKING_S", "StepFunction", "UpdateWorker", "worker_available"]

StepFunction = Callable[[Sequence[Adam], np.ndarray, np.ndarray], None]
"""``step(optimizers, x, u)``: one update of the optimizers' networks on a minibatch
(x (N, n_x), u (N, n_u)), in place."""

_HEADER = struct.Struct("<ii")  # updates in this message, rows per minibatch
_DONE = b"d"

POLL_BEFORE_BLOCKING_S = 0.005
"""Seconds either side polls its pipe for the next message before it blocks on it."""


class _Receiver:
    """Receives the messages of one end of a pipe: each polled for up to
    :data:`POLL_BEFORE_BLOCKING_S`, then waited for. It polls with one ``select.poll`` object
    (about 0.5 us a look; ``Connection.poll`` builds a selector each time, about 8 us)."""

    def __init__(self, connection: Connection) -> None:
        self.connection = connection
        self._poller = select.poll()
        self._poller.register(connection.fileno(), select.POLLIN)  # and hang-up, always

    def receive(self) -> bytes:
        """The next message; ``EOFError`` once the other end has closed."""
        look = self._poller.poll
        deadline = time.perf_counter() + POLL_BEFORE_BLOCKING_S
        while not look(0) and time.perf_counter() < deadline:
            pass
        return self.connection.recv_bytes()


def worker_available() -> bool:
    """Whether a worker can run here: the ``fork`` start method and at least two CPUs."""
    return fork_available() and (os.cpu_count() or 1) >= 2


class UpdateWorker:
    """Runs ``step`` (a :data:`StepFunction`; the forked process has it as this one does) on
    ``optimizers`` in a forked process, on up to ``max_updates`` minibatches of up to
    ``max_rows`` rows of ``x_width`` and ``u_width`` columns per :meth:`submit`.

    Moves the optimizers' parameters, moments and step counts into memory shared with the
    worker. Use as a context manager or call :meth:`close`.
    """

    def __init__(
        self,
        optimizers: Sequence[Adam],
        step: StepFunction,
        max_updates: int,
        max_rows: int,
        x_width: int,
        u_width: int,
    ) -> None:
        sizes = [len(opt.net.flat) for opt in optimizers]
        floats = sum(3 * n for n in sizes) + max_updates * max_rows * (x_width + u_width)
        self._memory = mmap.mmap(-1, 8 * floats + 8 * len(optimizers))
        view = np.frombuffer(self._memory, dtype=np.float64, count=floats)
        step_counts = np.frombuffer(self._memory, np.int64, len(optimizers), offset=8 * floats)
        start = 0
        for k, (opt, n) in enumerate(zip(optimizers, sizes, strict=True)):
            opt.net.move_to(view[start : start + n])
            opt.move_to(view[start + n : start + 3 * n].reshape(2, n), step_counts[k : k + 1])
            start += 3 * n
        self._x = view[start : start + max_updates * max_rows * x_width].reshape(
            max_updates, max_rows, x_width
        )
        start += self._x.size
        self._u = view[start:].reshape(max_updates, max_rows, u_width)
        self._one_blas_thread = threadpool_limits(limits=1, user_api="blas")  # the child's too
        self._process, ours = start_helper(
            _serve, (list(optimizers), step, self._x, self._u), "nicu-arm update worker"
        )
        self._connection: Connection | None = ours
        self._receiver = _Receiver(ours)
        self._pending = False

    def submit(self, batches: Sequence[tuple[np.ndarray, np.ndarray]]) -> None:
        """Hand over minibatches ``[(x, u), ...]`` (all of one row count) to be stepped in order;
        returns at once (after the previous ones are done)."""
        self.wait()
        rows = len(batches[0][0]) if batches else 0
        for k, (x, u) in enumerate(batches):
            self._x[k, :rows] = x
            self._u[k, :rows] = u
        self._send(_HEADER.pack(len(batches), rows))
        self._pending = True

    def wait(self) -> None:
        """Return once every submitted update is done; raise what the worker raised."""
        if not self._pending:
            return
        self._pending = False
        reply = self._receive()
        if reply != _DONE:
            raise RuntimeError(f"the update worker failed:\n{reply.decode(errors='replace')}")

    def close(self) -> None:
        """Wait for the last update, then stop the worker. Safe to call twice."""
        if self._connection is None:
            return
        try:
            self.wait()
        finally:
            self._connection.close()
            self._connection = None
            self._process.join(timeout=5)
            self._one_blas_thread.restore_original_limits()

    def __enter__(self) -> UpdateWorker:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    def _send(self, message: bytes) -> None:
        if self._connection is None:
            raise RuntimeError("the update worker is closed")
        self._connection.send_bytes(message)

    def _receive(self) -> bytes:
        if self._connection is None:
            raise RuntimeError("the update worker is closed")
        try:
            return self._receiver.receive()
        except EOFError:
            raise RuntimeError(
                f"the update worker exited (code {self._process.exitcode})"
            ) from None


def _serve(
    connection: Connection,
    optimizers: list[Adam],
    step: StepFunction,
    x: np.ndarray,
    u: np.ndarray,
) -> None:
    """The worker's loop: step the minibatches each message names, answer when done."""
    receiver = _Receiver(connection)
    while True:
        try:
            message = receiver.receive()
        except EOFError:
            return
        updates, rows = _HEADER.unpack(message)
        try:
            for k in range(updates):
                step(optimizers, x[k, :rows], u[k, :rows])
        except Exception:  # reported to the main process, which raises it
            connection.send_bytes(traceback.format_exc().encode())
        else:
            connection.send_bytes(_DONE)
