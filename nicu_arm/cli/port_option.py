"""Options shared by subcommands: ``--robot``, ``--backend``/``--port``, and the ``--port`` of
the bus tools (a device path or ``sim:ROBOT``).

``sim:ROBOT`` (e.g. ``sim:nicu``) means an in-process virtual bus with that robot's servos on
kinematic joints (:func:`nicu_arm.virtual_hardware.build_kinematic_bus`); anything else is a serial
device path such as ``/dev/ttyUSB0``.
"""

from __future__ import annotations

import argparse

from hal.bus import Bus
from hal.ports import open_port
from nicu_arm.robot_config import load_robot
from nicu_arm.virtual_hardware import build_kinematic_bus

__all__ = [
    "SIM_PREFIX",
    "add_backend_arguments",
    "add_port_argument",
    "add_robot_argument",
    "open_bus",
]

SIM_PREFIX = "sim:"


def add_robot_argument(parser: argparse.ArgumentParser) -> None:
    """``--robot NAME|PATH.yaml`` (default: nicu)."""
    parser.add_argument(
        "--robot",
        default="nicu",
        help="robot name (nicu, suralp, planar5) or a robot YAML (default: nicu)",
    )


def add_backend_arguments(parser: argparse.ArgumentParser) -> None:
    """``--backend sim|serial`` and the ``--port`` that ``serial`` needs."""
    parser.add_argument(
        "--backend",
        choices=["sim", "serial"],
        default="sim",
        help="sim: the in-process simulator (default); serial: a device given by --port",
    )
    parser.add_argument(
        "--port",
        help="serial device for --backend serial, e.g. /dev/ttyUSB0 or the path printed by "
        "`nicu-arm virtual-bus`",
    )


def add_port_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--port",
        required=True,
        metavar="PATH",
        help="serial device (e.g. /dev/ttyUSB0), or sim:ROBOT (e.g. sim:nicu) for an in-process "
        "virtual bus of that robot",
    )


def open_bus(port: str, baudrate: int) -> Bus:
    """A :class:`~hal.bus.Bus` at ``baudrate`` bps on the device ``port`` or on ``sim:ROBOT``."""
    if port.startswith(SIM_PREFIX):
        virtual = build_kinematic_bus(load_robot(port[len(SIM_PREFIX) :]))
        return Bus(open_port(virtual, baudrate), baudrate)
    return Bus.open(port, baudrate)
