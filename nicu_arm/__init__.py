"""nicu-arm: goal babbling for Dynamixel servo arms, on the real bus or a PyBullet virtual bus."""

__version__ = "0.1.0"

import nicu_arm.simulator.scheme  # noqa: F401 (registers the sim: port scheme with hal.ports)
