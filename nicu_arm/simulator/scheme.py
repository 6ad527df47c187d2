"""Registers the ``sim:`` port scheme (:mod:`nicu_arm.simulator.spec`) with :mod:`hal.ports`.

Importing this module is cheap: the simulator proper (the virtual servos, PyBullet) is imported
only when a ``sim:`` port is opened.
"""

from __future__ import annotations

from dynamixel_sdk import PortHandler

from hal.ports import PortAddress, register_scheme
from nicu_arm.simulator.spec import SIM_SCHEME, SimSpec

__all__: list[str] = []


def _open(address: PortAddress, baudrate: int) -> PortHandler:
    from nicu_arm.simulator.hardware import open_sim_port

    return open_sim_port(SimSpec.from_address(address), baudrate)


register_scheme(SIM_SCHEME, _open)
