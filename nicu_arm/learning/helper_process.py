"""How a run's helper processes (the update worker, the plotter) start and end.

A helper is forked (it inherits the parent's modules and arrays, nothing is pickled) as a daemon
with one pipe to the main process. It ignores Ctrl-C and SIGTERM, since the main process saves
the run and then closes it, and it should end when its pipe reports EOF: the main process closed
its end or died. It needs the ``fork`` start method (Linux, macOS).
"""

from __future__ import annotations

import multiprocessing
import signal
from collections.abc import Callable
from multiprocessing.connection import Connection
from multiprocessing.process import BaseProcess
from typing import Any

__all__ = ["fork_available", "start_helper"]


def fork_available() -> bool:
    """Whether helpers can be forked here."""
    return "fork" in multiprocessing.get_all_start_methods()


def start_helper(
    serve: Callable[..., None], args: tuple[Any, ...], name: str
) -> tuple[BaseProcess, Connection]:
    """Fork a helper running ``serve(connection, *args)``; returns it and this side's end of its
    pipe."""
    ours, theirs = multiprocessing.Pipe()
    context = multiprocessing.get_context("fork")
    process = context.Process(target=_run, args=(serve, theirs, ours, args), name=name, daemon=True)
    process.start()
    theirs.close()
    return process, ours


def _run(
    serve: Callable[..., None],
    connection: Connection,
    parents_end: Connection,
    args: tuple[Any, ...],
) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    parents_end.close()  # so that the main process closing or dying gives the helper EOF
    serve(connection, *args)
