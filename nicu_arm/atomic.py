"""Atomic file writes: a reader sees the old file or the new one, never a torn mix.

The data goes to a temporary file in the target's directory, is flushed and fsynced, and then
renamed over the target with :func:`os.replace`; the directory is fsynced so the rename survives
a power cut.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import BinaryIO

__all__ = ["atomic_write", "atomic_write_bytes", "atomic_write_text", "remove_stale_temporaries"]


def atomic_write(path: str | Path, write: Callable[[BinaryIO], object]) -> None:
    """Create or replace ``path`` atomically with what ``write`` writes to a binary stream."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    descriptor, temporary = tempfile.mkstemp(prefix=f".{target.name}.", dir=target.parent)
    try:
        with os.fdopen(descriptor, "wb") as stream:
            write(stream)
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(temporary, target)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
    directory = os.open(target.parent, os.O_RDONLY)
    try:
        os.fsync(directory)
    finally:
        os.close(directory)


def atomic_write_bytes(path: str | Path, data: bytes) -> None:
    """Create or replace ``path`` atomically with ``data``."""
    atomic_write(path, lambda stream: stream.write(data))


def atomic_write_text(path: str | Path, text: str) -> None:
    """Create or replace ``path`` atomically with ``text`` (UTF-8)."""
    atomic_write_bytes(path, text.encode("utf-8"))


def remove_stale_temporaries(directory: str | Path, names: list[str]) -> int:
    """Delete the temporary files a killed writer left for ``names`` in ``directory``.

    Only for a directory no other process is writing to. Returns how many were removed.
    """
    removed = 0
    for name in names:
        for stale in Path(directory).glob(f".{name}.*"):
            stale.unlink(missing_ok=True)
            removed += 1
    return removed
