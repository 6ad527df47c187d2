"""Draw a run's plots in a second process that loaded matplotlib while the run went on.

Importing matplotlib takes about 0.3 s and a first figure sets up fonts and text for another
0.1 s. A :class:`Plotter` forks a process as a babble starts; it imports
:mod:`nicu_arm.learning.figures` (matplotlib) and draws a throw-away figure at once, on the other
core, and then waits for plot jobs. At the end of the run the main process hands it the jobs
(``figures`` function names and their arguments), writes the weights meanwhile, and waits for the
files. The plotter runs at a lower priority (:data:`NICENESS`): loading matplotlib takes the
core the update worker needs (the first 300 samples of a 10,000-sample babble took 1.0 s instead
of 0.6 s at the same priority). The plotter draws one job itself and each other one in a forked
copy of itself, so a 10,000-sample run's three plots take about the time of the slowest.
:func:`draw_here` draws the same jobs in-process, where there is no ``fork``.

The plotter is a helper process (:mod:`nicu_arm.learning.helper_process`: forked, deaf to Ctrl-C,
gone with its pipe).
"""

from __future__ import annotations

import io
import os
import traceback
from multiprocessing.connection import Connection
from typing import Any

from nicu_arm.learning.helper_process import fork_available, start_helper

__all__ = ["NICENESS", "PlotJob", "Plotter", "draw_here", "plotter_available"]

NICENESS = 10
"""How much lower the plotter's priority is than the main process's (``os.nice`` increment)."""

PlotJob = tuple[str, tuple[Any, ...], dict[str, Any]]
"""A plot to draw: the name of a :mod:`nicu_arm.learning.figures` function, its arguments and
keywords."""


def plotter_available() -> bool:
    """Whether a plotter can run here: the ``fork`` start method."""
    return fork_available()


def draw_here(jobs: list[PlotJob]) -> None:
    """Draw ``jobs`` in this process."""
    from nicu_arm.learning import figures  # matplotlib, only when there is something to draw

    for name, args, kwargs in jobs:
        getattr(figures, name)(*args, **kwargs)


class Plotter:
    """A forked process that draws :data:`PlotJob` lists; use as a context manager or call
    :meth:`close`."""

    def __init__(self) -> None:
        self._process, ours = start_helper(_serve, (), "nicu-arm plotter")
        self._connection: Connection | None = ours

    def start(self, jobs: list[PlotJob]) -> None:
        """Hand ``jobs`` over to be drawn; returns at once (:meth:`finish` waits for them)."""
        if self._connection is None:
            raise RuntimeError("the plotter is closed")
        try:
            self._connection.send(jobs)
        except BrokenPipeError:
            raise RuntimeError(f"the plotter exited (code {self._process.exitcode})") from None

    def finish(self) -> None:
        """Return when the jobs handed over are drawn and their files written; raise
        ``RuntimeError`` with the plotter's traceback if a plot failed, or if it is gone."""
        if self._connection is None:
            raise RuntimeError("the plotter is closed")
        try:
            failure = self._connection.recv()
        except EOFError:
            raise RuntimeError(f"the plotter exited (code {self._process.exitcode})") from None
        if failure is not None:
            raise RuntimeError(f"drawing the plots failed:\n{failure}")

    def close(self) -> None:
        """Stop the plotter. Safe to call twice."""
        if self._connection is not None:
            self._connection.close()
            self._connection = None
            self._process.join(timeout=5)

    def __enter__(self) -> Plotter:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()


def _serve(connection: Connection) -> None:
    """The plotter's loop: import matplotlib and warm it up, then draw each job list it is
    sent, one job per process."""
    os.nice(NICENESS)
    _warm_up()
    while True:
        try:
            jobs = connection.recv()
        except EOFError:
            return
        connection.send(_draw_in_parallel(jobs))


def _warm_up() -> None:
    """Draw a throw-away figure: fonts, the log axis' tick labels (mathtext) and the PNG
    writer are set up before the first real plot needs them."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=(2, 2))
    FigureCanvasAgg(figure)
    axes = figure.subplots()
    axes.plot([1, 10, 100], [1, 10, 100], marker=".")
    axes.set_yscale("log")
    axes.set_title("warm-up")
    figure.tight_layout()
    figure.savefig(io.BytesIO(), format="png")


def _draw_in_parallel(jobs: list[PlotJob]) -> str | None:
    """Draw the first job here and each other one in a forked copy of this process, which has
    matplotlib loaded; the first failure's traceback, or None."""
    children = []
    for job in jobs[1:]:
        read_end, write_end = os.pipe()
        pid = os.fork()
        if pid == 0:  # the copy: draw, report, and leave without running any cleanup
            os.close(read_end)
            code = 0
            try:
                draw_here([job])
            except BaseException:
                os.write(write_end, traceback.format_exc().encode())
                code = 1
            os._exit(code)
        os.close(write_end)
        children.append((pid, read_end))
    failures = []
    try:
        draw_here(jobs[:1])
    except Exception:
        failures.append(traceback.format_exc())
    for pid, read_end in children:
        with os.fdopen(read_end, "rb") as report:
            text = report.read().decode(errors="replace")
        _, status = os.waitpid(pid, 0)
        if text or status:
            failures.append(text or f"a drawing process ended with status {status}")
    return failures[0] if failures else None
