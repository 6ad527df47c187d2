"""Atomic file writes: a reader sees the old file or the new one, never a torn mix.

The data goes to a temporary file in the target's directory, is flushed and fsynced, and then
renamed over the target with :func:`os.replace`; the directory is fsynced so the rename survives
a power cut.

Permissions are the user's: a new file gets :data:`FILE_MODE` less the process umask (0644 under
the usual umask 022, 0640 under 027), a replaced file keeps its mode, and neither is ever
writable by other users (world-write is always cleared); missing directories get
:data:`DIRECTORY_MODE` less the umask.
"""

from __future__ import annotations

import contextlib
import os
import secrets
import stat
from collections.abc import Callable
from pathlib import Path
from typing import BinaryIO

__all__ = [
    "DIRECTORY_MODE",
    "FILE_MODE",
    "atomic_write",
    "atomic_write_bytes",
    "atomic_write_text",
    "make_directories",
    "remove_stale_temporaries",
]

FILE_MODE = 0o664
"""A new file's mode before the umask: read and write for the user and group, read for others."""
DIRECTORY_MODE = 0o775
"""A new directory's mode before the umask."""
_OTHERS_WRITE = stat.S_IWOTH


def make_directories(directory: str | Path) -> None:
    """Create ``directory`` and its missing parents with :data:`DIRECTORY_MODE` less the umask."""
    missing: list[Path] = []
    current = Path(directory)
    while not current.exists():
        missing.append(current)
        current = current.parent
    for each in reversed(missing):
        with contextlib.suppress(FileExistsError):  # made meanwhile by another writer
            each.mkdir(mode=DIRECTORY_MODE)


def _temporary_beside(target: Path) -> tuple[int, Path]:
    """A new, empty ``.NAME.RANDOM`` file beside ``target``, open for writing, with the mode
    the module docstring gives."""
    try:
        kept = stat.S_IMODE(target.stat().st_mode) & ~_OTHERS_WRITE
    except FileNotFoundError:
        kept = None
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0)
    while True:
        temporary = target.with_name(f".{target.name}.{secrets.token_hex(4)}")
        try:
            descriptor = os.open(temporary, flags, FILE_MODE)  # the kernel applies the umask
        except FileExistsError:
            continue
        if kept is not None:
            os.fchmod(descriptor, kept)
        return descriptor, temporary


def atomic_write(path: str | Path, write: Callable[[BinaryIO], object]) -> None:
    """Create or replace ``path`` atomically with what ``write`` writes to a binary stream."""
    target = Path(path)
    make_directories(target.parent)
    descriptor, temporary = _temporary_beside(target)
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
