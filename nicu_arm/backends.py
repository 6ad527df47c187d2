"""Open an :class:`~nicu_arm.arm.Arm` on a backend: ``sim`` (in-process virtual bus on PyBullet)
or ``serial`` (a device path: a USB adapter, or the pty of ``nicu-arm virtual-bus``).

Both backends build the same stack (``Bus`` on ``dynamixel_sdk`` → MX drivers → calibration →
safety → ``Arm``); they differ only in where the bytes go, how time passes between polls, and how
the hand is sensed (PyBullet's hand link on ``sim``, forward kinematics on ``serial``).
"""

from __future__ import annotations

import logging
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np

from hal.bus import Bus
from hal.ports import open_port
from nicu_arm.arm import Arm, KinematicHandSensor
from nicu_arm.calibrate import calibrate, write_firmware_limits
from nicu_arm.calibration import Calibration, CalibrationError, load_calibration
from nicu_arm.collision import CollisionChecker
from nicu_arm.paths import calibration_path
from nicu_arm.robot_config import RobotConfig
from nicu_arm.safety import SafetyPolicy
from nicu_arm.simulated_person import SimulatedPerson
from nicu_arm.virtual_hardware import VirtualHardware, build_virtual_hardware

__all__ = ["Backend", "Session", "open_session", "sim_calibration"]

_log = logging.getLogger(__name__)

Backend = Literal["sim", "serial"]


@dataclass
class Session:
    """An open arm and what it runs on. ``hardware`` is the simulator on the ``sim`` backend."""

    arm: Arm
    bus: Bus
    calibration: Calibration
    calibration_file: Path
    hardware: VirtualHardware | None


class _WorldHandSensor:
    """Hand position from the simulator's ground truth (the URDF hand link, base frame)."""

    def __init__(self, hardware: VirtualHardware) -> None:
        self._hardware = hardware

    def hand_position(self, joints: np.ndarray) -> np.ndarray:
        return self._hardware.hand_position()


def sim_calibration(robot: RobotConfig, hardware: VirtualHardware, bus: Bus) -> Calibration:
    """Calibrate the simulated arm unattended (the simulated person moves the limp joints)."""
    person = SimulatedPerson(robot, hardware.pybullet_world())
    return calibrate(robot, bus, person, backend="sim")


def _calibration_for(
    robot: RobotConfig,
    backend: Backend,
    bus: Bus,
    hardware: VirtualHardware | None,
    file: Path | None,
) -> tuple[Calibration, Path]:
    path = file if file is not None else calibration_path(robot.name, backend)
    if path.is_file() or file is not None or hardware is None:
        calibration = load_calibration(path)
    else:
        _log.info("no calibration at %s: calibrating the simulated arm", path)
        calibration = sim_calibration(robot, hardware, bus)
        calibration.save(path)
    calibration.check_fits(robot)
    if hardware is not None:  # fresh virtual servos: set the limits a configured arm would have
        write_firmware_limits(robot, bus, calibration)
    if calibration.backend != backend:
        # an explicit file may come from another backend: the simulator's calibration is right
        # for a `nicu-arm virtual-bus` arm reached over --backend serial
        _log.warning("%s was measured on the %r backend, used on %r", path,
                     calibration.backend, backend)
    return calibration, path


@contextmanager
def open_session(
    robot: RobotConfig,
    backend: Backend,
    *,
    port: str | None = None,
    calibration_file: Path | None = None,
    collision_check: bool = True,
    gui: bool = False,
) -> Iterator[Session]:
    """Open ``robot`` on ``backend`` for a ``with`` block; the arm is left limp on exit.

    ``sim`` builds the virtual bus in-process and, if no calibration file exists yet, calibrates
    the simulated arm first and saves it. ``serial`` needs ``port`` and an existing calibration.
    """
    if backend == "serial" and not port:
        raise CalibrationError("--backend serial needs --port PATH (e.g. /dev/ttyUSB0)")
    with build_virtual_hardware(robot, gui=gui) if backend == "sim" else _no_hardware() as hw:
        target = hw.bus if hw is not None else str(port)
        bus = Bus(open_port(target, robot.bus.baudrate), robot.bus.baudrate)
        try:
            calibration, path = _calibration_for(robot, backend, bus, hw, calibration_file)
            checker = CollisionChecker(robot) if collision_check else None
            policy = SafetyPolicy(robot, calibration, checker)
            if hw is not None:
                arm = Arm(
                    robot, bus, calibration, policy, _WorldHandSensor(hw),
                    wait=hw.bus.wait, clock=lambda: hw.bus.now,
                )
            else:
                arm = Arm(
                    robot, bus, calibration, policy, KinematicHandSensor(robot),
                    moving_speed=robot.safety.serial_moving_speed,
                )
            with arm:
                yield Session(arm, bus, calibration, path, hw)
            if checker is not None:
                checker.close()
        finally:
            bus.close()


@contextmanager
def _no_hardware() -> Iterator[None]:
    yield None
