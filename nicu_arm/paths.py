"""Where nicu-arm keeps its files: calibrations and babbling runs.

Everything lives under one data directory: ``$NICU_ARM_HOME`` if set, else
``$XDG_DATA_HOME/nicu-arm``, else ``~/.local/share/nicu-arm``.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["calibration_path", "data_home", "runs_dir"]


def data_home() -> Path:
    """The root of nicu-arm's data directory (not created here)."""
    explicit = os.environ.get("NICU_ARM_HOME")
    if explicit:
        return Path(explicit).expanduser()
    xdg = os.environ.get("XDG_DATA_HOME")
    base = Path(xdg).expanduser() if xdg else Path.home() / ".local" / "share"
    return base / "nicu-arm"


def calibration_path(robot: str, backend: str) -> Path:
    """Default calibration file of a robot on a backend (``sim`` or ``serial``)."""
    return data_home() / "calibration" / f"{robot}-{backend}.yaml"


def runs_dir(robot: str) -> Path:
    """Directory holding one sub-directory per babbling run of ``robot``."""
    return data_home() / "runs" / robot
