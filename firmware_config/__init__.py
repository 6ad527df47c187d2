"""Data files: Dynamixel control tables, motor models, robot configs and test benches, as YAML.

``CONTROL_TABLES_DIR``, ``MOTORS_DIR``, ``ROBOTS_DIR`` and ``BENCHES_DIR`` are real directories on
disk, also in an installed wheel. A bench is a robot config for measuring the simulated servo
(the pendulum of ``tools.bench_servo``), not an arm to learn: it opens like a robot, and the
lists of robots leave it out.
"""

from pathlib import Path

__all__ = ["BENCHES_DIR", "CONTROL_TABLES_DIR", "DATA_DIR", "MOTORS_DIR", "ROBOTS_DIR"]

DATA_DIR = Path(__file__).resolve().parent
CONTROL_TABLES_DIR = DATA_DIR / "control_tables"
MOTORS_DIR = DATA_DIR / "motors"
ROBOTS_DIR = DATA_DIR / "robots"
BENCHES_DIR = DATA_DIR / "benches"
