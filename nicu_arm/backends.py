"""Open an :class:`~nicu_arm.arm.Arm` on a port string: a ``sim:`` port or a serial device.

Both build the same stack (``Bus`` on ``dynamixel_sdk`` → MX drivers → calibration → safety →
``Arm``). What differs between the simulator and the real arm lives in two small classes:

================== ================================== =====================================
                   :class:`SimBackend` (``sim:...``)  :class:`SerialBackend` (a device)
================== ================================== =====================================
time between polls the virtual bus's simulated clock  ``time.sleep`` / ``time.monotonic``
hand sensor        the simulator's truth (world), or  URDF forward kinematics (kinematic),
                   kinematic or the simulated camera  or the camera placed by
                   on request (camera)                ``calibrate-camera`` (camera)
moving speed       ``safety.moving_speed``            ``safety.serial_moving_speed``
poll interval      :data:`SIM_POLL_INTERVAL_S`        :data:`~nicu_arm.arm.POLL_INTERVAL_S`
first poll         :data:`SIM_SETTLE_QUANTILE`        :data:`~nicu_arm.arm.SETTLE_QUANTILE`
calibration        made unattended if missing; the    must exist (``nicu-arm calibrate``)
                   fresh servos get firmware limits
================== ================================== =====================================
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Literal

from hal.bus import Bus
from nicu_arm.arm import POLL_INTERVAL_S, SETTLE_QUANTILE, Arm
from nicu_arm.calibration import Calibration, load_calibration
from nicu_arm.calibration_procedure import calibrate, write_firmware_limits
from nicu_arm.collision import CollisionChecker
from nicu_arm.errors import SimulatorError, UsageError
from nicu_arm.paths import calibration_path
from nicu_arm.robot_config import RobotConfig
from nicu_arm.safety import SafetyPolicy
from nicu_arm.sensors import (
    HandSensor,
    SensorContext,
    SensorKind,
    build_sensor,
    check_installed,
    sensor_kind,
)
from nicu_arm.simulator import is_sim_port

if TYPE_CHECKING:
    from nicu_arm.simulator import VirtualHardware

__all__ = [
    "SIM_POLL_INTERVAL_S",
    "SIM_SETTLE_QUANTILE",
    "Backend",
    "BackendName",
    "SerialBackend",
    "Session",
    "SimBackend",
    "backend_for",
    "open_session",
    "sim_calibration",
]

_log = logging.getLogger(__name__)

BackendName = Literal["sim", "serial"]
SIM_POLL_INTERVAL_S = 0.02
"""Seconds of simulated time between the polls of a move still under way on the simulator, and
:data:`SIM_SETTLE_QUANTILE` the share of moves the first poll should find stopped. A poll of the
simulated bus costs as much CPU time as stepping about 60 ms of simulated motion (0.3 ms against
5 us per simulated ms, in a babble on two cores), so the simulator waits longer before its first
poll than a real bus and polls less often: a late poll wastes a little stepping, an early one a
whole poll. Measured over 10,000-sample babbles of the simulated NICU (1.2 rad/s moves, 55 ms
mean settle): 20 ms and 85 % took 1.29 polls and 68 ms of motion per sample, the 35 ms and 70 %
of a real-bus-like schedule 1.48 polls and 71 ms; 15 ms or 90 % cost the same as 20 ms and 85 %
within a percent."""
SIM_SETTLE_QUANTILE = 0.85
"""See :data:`SIM_POLL_INTERVAL_S`."""


def sim_calibration(robot: RobotConfig, hardware: VirtualHardware, bus: Bus) -> Calibration:
    """Calibrate the simulated arm unattended (the simulated person moves the limp joints)."""
    from nicu_arm.simulator import SimulatedPerson

    person = SimulatedPerson(robot, hardware.pybullet_world())
    return calibrate(robot, bus, person, backend="sim")


class Backend:
    """What a backend decides: how time passes, how fast moves go, how the hand is sensed and
    where the calibration comes from. :attr:`wait` and :attr:`clock` are in seconds."""

    name: BackendName

    def __init__(
        self,
        robot: RobotConfig,
        wait: Callable[[float], None],
        clock: Callable[[], float],
        moving_speed: int,
        poll_interval: float,
        settle_quantile: float,
    ) -> None:
        self.robot = robot
        self.wait = wait
        self.clock = clock
        self.moving_speed = moving_speed
        """Moving Speed register for moves (register units)."""
        self.poll_interval = poll_interval
        """Seconds between the polls of a move still under way."""
        self.settle_quantile = settle_quantile
        """Share of moves the first poll of a move should find stopped (see
        :class:`~nicu_arm.arm.Arm`)."""

    default_sensor: str
    """The name of the hand sensor used when none is asked for (:mod:`nicu_arm.sensors`)."""
    simulator: VirtualHardware | None = None

    def hand_sensor(self, kind: SensorKind) -> HandSensor:
        """The hand sensor ``kind`` on this backend; a usage error if it cannot have one."""
        return build_sensor(kind, SensorContext(self.robot, self.name, self.simulator))

    def calibration(self, bus: Bus, file: Path | None) -> tuple[Calibration, Path]:
        """The calibration in ``file`` or the backend's default file, and its path."""
        raise NotImplementedError

    def _default_file(self, file: Path | None) -> Path:
        return file if file is not None else calibration_path(self.robot.name, self.name)


class SerialBackend(Backend):
    """A real arm behind a serial device (or a ``nicu-arm virtual-bus`` pty): wall-clock time,
    slow moves, the hand by forward kinematics, a calibration that must exist."""

    name: BackendName = "serial"
    default_sensor = "kinematic"

    def __init__(self, robot: RobotConfig) -> None:
        super().__init__(
            robot,
            time.sleep,
            time.monotonic,
            robot.safety.serial_moving_speed,
            POLL_INTERVAL_S,
            SETTLE_QUANTILE,
        )

    def calibration(self, bus: Bus, file: Path | None) -> tuple[Calibration, Path]:
        path = self._default_file(file)
        return load_calibration(path), path


class SimBackend(Backend):
    """The simulator behind a ``sim:`` port: simulated time, the true hand, a calibration made
    unattended when there is none yet.

    The arm's waits only move the virtual bus's clock (:meth:`~hal.virtual.bus.VirtualBus.elapse`):
    the world and the servos' firmware catch up at the next packet, or when the world is looked
    at, in one go rather than once for the wait and once for the packet."""

    name: BackendName = "sim"
    default_sensor = "world"

    def __init__(self, robot: RobotConfig, hardware: VirtualHardware) -> None:
        bus = hardware.bus
        super().__init__(
            robot,
            bus.elapse,
            lambda: bus.now,
            robot.safety.moving_speed,
            SIM_POLL_INTERVAL_S,
            SIM_SETTLE_QUANTILE,
        )
        self.simulator: VirtualHardware = hardware

    def calibration(self, bus: Bus, file: Path | None) -> tuple[Calibration, Path]:
        """Also writes the limits a configured arm has to the fresh virtual servos."""
        path = self._default_file(file)
        if file is None and not path.is_file():
            _log.info("no calibration at %s: calibrating the simulated arm", path)
            sim_calibration(self.robot, self.simulator, bus).save(path)
        calibration = load_calibration(path)
        calibration.check_fits(self.robot)
        write_firmware_limits(self.robot, bus, calibration)
        return calibration, path


def backend_for(robot: RobotConfig, bus: Bus) -> Backend:
    """The backend of the port ``bus`` runs on: the simulator of a ``sim:`` port, else serial."""
    if not is_sim_port(bus.port_name):
        return SerialBackend(robot)
    from nicu_arm.simulator import SimPort  # the emulator, only when simulating

    port = bus.port
    assert isinstance(port, SimPort)
    return SimBackend(robot, port.hardware)


@dataclass
class Session:
    """An open arm and what it runs on."""

    arm: Arm
    bus: Bus
    backend: Backend
    calibration: Calibration
    calibration_file: Path
    sensor: SensorKind

    @property
    def simulator(self) -> VirtualHardware:
        """The simulated robot behind a ``sim:`` port (for tests, tools and fault injection);
        :class:`~nicu_arm.errors.SimulatorError` on a real bus."""
        if not isinstance(self.backend, SimBackend):
            raise SimulatorError(f"{self.bus.port_name} is a real bus, not the simulator")
        return self.backend.simulator


@contextmanager
def open_session(
    robot: RobotConfig,
    port: str,
    *,
    calibration_file: Path | None = None,
    collision_check: bool = True,
    sensor: str | None = None,
) -> Iterator[Session]:
    """Open ``robot`` on the port string ``port`` for a ``with`` block; limp on exit.

    A ``sim:`` port builds the simulator in-process (and, if no calibration file exists yet,
    calibrates the simulated arm first and saves it); a device path needs an existing
    calibration. ``sensor`` names the hand sensor (default: the backend's own).
    """
    asked = None if sensor is None else sensor_kind(sensor)
    if asked is not None:
        if asked.needs_simulator and not is_sim_port(port):
            raise UsageError(f"--sensor {asked.name} needs the simulator, not --port {port}")
        check_installed(asked)
    with Bus.open(
        port,
        robot.bus.baudrate,
        protocol=robot.bus.protocol,
        fast_sync_read=robot.bus.fast_sync_read,
    ) as bus:
        backend = backend_for(robot, bus)
        calibration, path = backend.calibration(bus, calibration_file)
        if calibration.backend != backend.name:
            # an explicit file may come from another backend: the simulator's calibration is
            # right for a `nicu-arm virtual-bus` arm reached through its pty
            _log.warning(
                "%s was measured on the %r backend, used on %r",
                path,
                calibration.backend,
                backend.name,
            )
        checker = CollisionChecker(robot) if collision_check else None
        policy = SafetyPolicy(robot, calibration, checker)
        kind = asked or sensor_kind(backend.default_sensor)
        hand_sensor = backend.hand_sensor(kind)
        try:
            arm = Arm(
                robot,
                bus,
                calibration,
                policy,
                hand_sensor,
                wait=backend.wait,
                clock=backend.clock,
                moving_speed=backend.moving_speed,
                poll_interval=backend.poll_interval,
                settle_quantile=backend.settle_quantile,
            )
            with arm:
                yield Session(arm, bus, backend, calibration, path, kind)
        finally:
            close = getattr(hand_sensor, "close", None)  # a camera the sensor owns
            if close is not None:
                close()
        if checker is not None:
            checker.close()
