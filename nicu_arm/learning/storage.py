"""Atomic writing and pickle-free reading of ``.npz`` files with embedded JSON metadata.

The metadata travels inside the archive as a 0-d unicode array named ``__meta__``, so one
``os.replace`` swaps arrays and metadata together: a reader sees the old file or the new one,
never a mix or a torn write.
"""

from __future__ import annotations

import io
import json
from pathlib import Path
from typing import Any

import numpy as np

from nicu_arm.atomic import atomic_write_bytes

__all__ = ["read_npz", "write_npz"]

_META = "__meta__"


def write_npz(path: str | Path, arrays: dict[str, np.ndarray], meta: dict[str, Any]) -> Path:
    """Atomically write ``arrays`` and JSON ``meta`` as one compressed ``.npz``."""
    if _META in arrays:
        raise ValueError(f"array name {_META!r} is reserved")
    buffer = io.BytesIO()
    np.savez_compressed(buffer, **arrays, **{_META: np.array(json.dumps(meta))})
    atomic_write_bytes(path, buffer.getvalue())
    return Path(path)


def read_npz(path: str | Path) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Read a file written by :func:`write_npz` without pickle: ``(arrays, meta)``."""
    with np.load(path, allow_pickle=False) as data:
        arrays = {k: data[k] for k in data.files if k != _META}
        meta = json.loads(str(data[_META]))
    return arrays, meta
