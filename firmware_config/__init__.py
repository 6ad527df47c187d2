"""Data files: Dynamixel control tables and robot configs, as YAML.

``CONTROL_TABLES_DIR`` and ``ROBOTS_DIR`` are real directories on disk, also in an installed wheel.
"""

from pathlib import Path

__all__ = ["CONTROL_TABLES_DIR", "DATA_DIR", "ROBOTS_DIR"]

DATA_DIR = Path(__file__).resolve().parent
CONTROL_TABLES_DIR = DATA_DIR / "control_tables"
ROBOTS_DIR = DATA_DIR / "robots"
