"""Data files: Dynamixel control tables, motor models and robot configs, as YAML.

``CONTROL_TABLES_DIR``, ``MOTORS_DIR`` and ``ROBOTS_DIR`` are real directories on disk, also in an
installed wheel.
"""

from pathlib import Path

__all__ = ["CONTROL_TABLES_DIR", "DATA_DIR", "MOTORS_DIR", "ROBOTS_DIR"]

DATA_DIR = Path(__file__).resolve().parent
CONTROL_TABLES_DIR = DATA_DIR / "control_tables"
MOTORS_DIR = DATA_DIR / "motors"
ROBOTS_DIR = DATA_DIR / "robots"
