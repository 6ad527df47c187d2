"""The ``--help`` description of a tool: the first paragraph of its module docstring."""

from __future__ import annotations

__all__ = ["description"]


def description(doc: str | None) -> str:
    """The first paragraph of ``doc`` on one line, with reST's double backticks made single
    (argparse wraps it to the terminal's width)."""
    first = (doc or "").strip().split("\n\n")[0]
    return " ".join(first.split()).replace("``", "`")
