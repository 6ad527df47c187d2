"""Options every command shares: ``--robot``, and where the servos are: ``--backend``/``--port``.

One port string names the bus in every command (:mod:`hal.ports`): a serial device path, or
``sim:ROBOT?options`` for the simulator (:mod:`nicu_arm.simulator.spec`). ``--backend`` is the short
way to say which: ``sim`` (the default) is ``--port sim:ROBOT``; ``serial`` needs ``--port
DEVICE``. :func:`robot_and_port` resolves the three options into a robot config and a port.
"""

from __future__ import annotations

import argparse
from dataclasses import replace

from hal.errors import ConfigError
from hal.ports import PortAddress, parse_port
from nicu_arm.errors import UsageError
from nicu_arm.robot_config import RobotConfig, known_robots, load_robot, robot_config_path
from nicu_arm.sensors import SENSORS, sensor_kind
from nicu_arm.simulator import SIM_SCHEME, SimSpec

__all__ = [
    "PORT_FORMS",
    "add_port_arguments",
    "add_robot_argument",
    "add_sensor_argument",
    "add_world_arguments",
    "backend_of",
    "robot_and_port",
    "robot_name_or_path",
    "seeing_sensors",
    "sees_markers",
    "sim_spec",
    "world_port",
]

DEFAULT_ROBOT = "nicu"

PORT_FORMS = (
    "a serial device (/dev/ttyUSB0, /dev/serial/by-id/..., COM3, or the pty printed by "
    "`nicu-arm virtual-bus`), or sim:ROBOT[?physics=pybullet|kinematic&servo=ideal|dc"
    "&voltage=V&faults=SPEC&gap=SPEC&load=KG@M&gui=1] for the simulator (e.g. sim:nicu, "
    "'sim:nicu?servo=dc&voltage=11', 'sim:nicu?physics=kinematic&faults=drop=0.01')"
)
"""How a port is written, for ``--help`` texts."""


def robot_name_or_path(text: str) -> str:
    """``--robot``'s value, checked: a shipped robot's name or a robot YAML's path (an unknown
    name is a usage error that names the known robots)."""
    try:
        robot_config_path(text)
    except ConfigError:
        raise argparse.ArgumentTypeError(
            f"unknown robot {text!r}; known robots: {', '.join(known_robots())}, or a path to "
            "a robot YAML"
        ) from None
    return text


def add_robot_argument(parser: argparse.ArgumentParser) -> None:
    """``--robot NAME|PATH.yaml`` (default: the robot of a ``sim:`` port, else nicu)."""
    parser.add_argument(
        "--robot",
        type=robot_name_or_path,
        help=f"robot name ({', '.join(known_robots())}) or a robot YAML (default: the robot "
        f"of a sim: --port, else {DEFAULT_ROBOT})",
    )


def add_port_arguments(parser: argparse.ArgumentParser) -> None:
    """``--backend sim|serial`` and ``--port PORT``, the same in every command."""
    parser.add_argument(
        "--backend",
        choices=["sim", "serial"],
        help="sim: the in-process simulator, the same as --port sim:ROBOT (the default when "
        "--port is not given); serial: a real bus, needs --port DEVICE",
    )
    parser.add_argument("--port", metavar="PORT", help=f"where the servos are: {PORT_FORMS}")


def _address(text: str) -> PortAddress:
    try:
        return parse_port(text)
    except ConfigError as error:
        raise UsageError(f"--port {text}: {error.problem}") from None


def robot_and_port(args: argparse.Namespace) -> tuple[RobotConfig, str]:
    """The robot config and the port string that ``--robot``, ``--backend`` and ``--port`` name.

    Raises :class:`~nicu_arm.errors.UsageError` when they contradict each other: ``--backend
    serial`` without a device, ``--backend sim`` with a device, or a ``sim:`` port of another
    robot than ``--robot``.
    """
    port: str | None = args.port
    backend: str | None = getattr(args, "backend", None)
    port_robot: str | None = None
    if port is not None:
        address = _address(port)
        simulated = address.scheme == SIM_SCHEME
        if backend == "serial" and simulated:
            raise UsageError(f"--backend serial needs a device, not --port {port}")
        if backend == "sim" and not simulated:
            raise UsageError(
                f"--backend sim runs the simulator, but --port {port} is a device: drop one"
            )
        if simulated:
            port_robot = sim_spec(port, "--port").robot
    elif backend == "serial":
        raise UsageError(
            "--backend serial needs --port DEVICE (e.g. /dev/ttyUSB0, or the pty printed by "
            "`nicu-arm virtual-bus`)"
        )
    robot = load_robot(args.robot or port_robot or DEFAULT_ROBOT)
    if port_robot is not None and args.robot and load_robot(port_robot).name != robot.name:
        raise UsageError(f"--port {port} simulates {port_robot!r}, but --robot is {args.robot!r}")
    if port is None:
        port = SimSpec(args.robot or DEFAULT_ROBOT).port_string()
    return robot, port


def backend_of(port: str) -> str:
    """The backend a resolved port string means: ``sim`` for a ``sim:`` port, else ``serial``."""
    return "sim" if _address(port).scheme == SIM_SCHEME else "serial"


def sim_spec(port: str, option: str) -> SimSpec:
    """The simulator a ``sim:`` port names; a usage error naming ``option`` (which needs the
    simulator) for any other port."""
    address = _address(port)
    if address.scheme != SIM_SCHEME:
        raise UsageError(f"{option} needs the simulator (--backend sim), not --port {port}")
    try:
        spec = SimSpec.from_address(address)
    except ConfigError as error:
        raise UsageError(f"--port {port}: {error.field}: {error.problem}") from None
    try:
        robot_name_or_path(spec.robot)
    except argparse.ArgumentTypeError as error:
        raise UsageError(f"--port {port}: {error}") from None
    return spec


def add_world_arguments(parser: argparse.ArgumentParser, *, faults: bool = True) -> None:
    """``--reality-gap SPEC`` (and ``--faults SPEC``): how the simulated world differs."""
    parser.add_argument(
        "--reality-gap",
        metavar="SPEC",
        help="simulator only: build the simulated arm from a perturbed URDF, e.g. "
        "'links=0.01,offsets=2,backlash=0.3,seed=1' (every link longer or shorter by up to "
        "0.01 m, every joint's zero turned by up to 2 degrees, seeded; 0.3 degrees of play "
        "between each servo and its link, taken up on the side the load pushes); the software "
        "keeps the nominal URDF. The same as --port 'sim:ROBOT?gap=SPEC'",
    )
    if faults:
        parser.add_argument(
            "--faults",
            metavar="SPEC",
            help="simulator only: inject seeded bus faults, e.g. 'drop=0.01,corrupt=0.001,"
            "seed=7' (grammar as for `nicu-arm virtual-bus --faults`; times on the "
            "simulator's clock); the same as --port 'sim:ROBOT?faults=SPEC'",
        )


def world_port(port: str, args: argparse.Namespace) -> str:
    """``port`` with the ``--faults`` and ``--reality-gap`` of ``args`` written into it (they
    need a ``sim:`` port, and must not be given twice)."""
    faults: str | None = getattr(args, "faults", None)
    gap: str | None = getattr(args, "reality_gap", None)
    if faults is None and gap is None:
        return port
    spec = sim_spec(port, "--faults" if gap is None else "--reality-gap")
    for option, given, present in (
        ("--faults", faults, spec.faults),
        ("--reality-gap", gap, spec.gap),
    ):
        if given is not None and present is not None:
            raise UsageError(f"give {option} either in --port or as {option}, not both")
    changed = replace(spec, faults=faults or spec.faults, gap=gap or spec.gap)
    try:
        return SimSpec.from_address(parse_port(changed.port_string())).port_string()
    except ConfigError as error:
        raise UsageError(f"{error.field}: {error.problem}") from None


def sees_markers(sensor: str | None) -> bool:
    """Whether the ``--sensor`` given (``None``: the backend's default, never a camera) sees
    the hand's marker in a picture."""
    return sensor is not None and sensor_kind(sensor).sees_markers


def seeing_sensors() -> str:
    """The ``--sensor`` names that see markers, for a usage error (``camera``)."""
    return " or ".join(name for name, kind in SENSORS.items() if kind.sees_markers)


def add_sensor_argument(parser: argparse.ArgumentParser) -> None:
    """``--sensor NAME``, one of the registry's sensors (:mod:`nicu_arm.sensors`)."""
    kinds = "; ".join(f"{kind.name}, {kind.help}" for kind in SENSORS.values())
    parser.add_argument(
        "--sensor",
        choices=list(SENSORS),
        help=f"how the hand is sensed (metres, base frame): {kinds}",
    )
