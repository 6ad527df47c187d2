"""Robot models (URDF). ``URDF_DIR`` is the real directory on disk, also in an installed wheel."""

from pathlib import Path

__all__ = ["URDF_DIR"]

URDF_DIR = Path(__file__).resolve().parent
