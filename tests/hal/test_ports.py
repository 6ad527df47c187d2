"""Port strings: one opener for device paths and registered schemes; the sim: scheme."""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

import pytest

from hal.bus import Bus
from hal.errors import ConfigError, NotConnectedError
from hal.ports import PortAddress, latency_timer_advice, open_port, parse_port, register_scheme
from hal.virtual.port import VirtualPortHandler
from nicu_arm.cli.options import robot_and_port
from nicu_arm.errors import UsageError
from nicu_arm.robot_config import load_robot
from nicu_arm.simulator.hardware import SimPort, build_kinematic_bus
from nicu_arm.simulator.spec import SimSpec, is_sim_port


@pytest.mark.parametrize(
    ("text", "scheme", "target", "options"),
    [
        ("/dev/ttyUSB0", None, "/dev/ttyUSB0", {}),
        ("COM3", None, "COM3", {}),
        ("C:\\ports\\x", None, "C:\\ports\\x", {}),
        ("sim:nicu", "sim", "nicu", {}),
        (
            "sim:nicu?physics=kinematic&faults=drop=0.01,seed=7",
            "sim",
            "nicu",
            {"physics": "kinematic", "faults": "drop=0.01,seed=7"},
        ),
        ("sim:/home/me/arm.yaml?gui=1", "sim", "/home/me/arm.yaml", {"gui": "1"}),
    ],
)
def test_parse_port(text: str, scheme: str | None, target: str, options: dict[str, str]) -> None:
    assert parse_port(text) == PortAddress(text, scheme, target, options)


@pytest.mark.parametrize(
    ("text", "problem"),
    [
        ("", "empty"),
        ("sim:", "needs a target"),
        ("sim:nicu?gui", "KEY=VALUE"),
        ("sim:nicu?gui=1&gui=0", "given twice"),
    ],
)
def test_malformed_ports_are_refused(text: str, problem: str) -> None:
    with pytest.raises(ConfigError, match=problem):
        parse_port(text)


def test_an_unregistered_scheme_says_which_are_known() -> None:
    with pytest.raises(NotConnectedError, match=r"no opener for tcp: ports \(known: sim:\)"):
        open_port("tcp:localhost", 1_000_000)


def test_a_registered_scheme_opens_through_bus_open() -> None:
    robot = load_robot("nicu")
    virtual = build_kinematic_bus(robot)

    def opener(address: PortAddress, baudrate: int) -> VirtualPortHandler:
        port = VirtualPortHandler(virtual, address.text)
        port.setBaudRate(baudrate)
        return port

    register_scheme("prepared", opener)
    with Bus.open("prepared:x", robot.bus.baudrate) as bus:
        assert bus.ping(11) == 310


def test_sim_port_builds_the_named_robot_and_closes_it() -> None:
    with Bus.open("sim:planar5?physics=kinematic", 1_000_000) as bus:
        port = bus.port
        assert isinstance(port, SimPort)
        assert port.hardware.robot.name == "planar5"
        assert bus.ping(port.hardware.robot.joints[0].servo_id) is not None
    assert not bus.port.is_open


def test_sim_spec_round_trip_and_refusals() -> None:
    spec = SimSpec("nicu", "kinematic", "drop=0.01,seed=7")
    text = spec.port_string()
    assert is_sim_port(text) and not is_sim_port("/dev/ttyUSB0")
    assert SimSpec.from_address(parse_port(text)) == spec
    assert SimSpec("nicu").port_string() == "sim:nicu"
    motor = SimSpec.from_address(parse_port("sim:pendulum-mx64?servo=dc&voltage=11.5"))
    assert (motor.servo, motor.voltage) == ("dc", 11.5)
    assert SimSpec.from_address(parse_port(motor.port_string())) == motor
    with pytest.raises(ConfigError, match="known: faults, gap, gui, load, physics, servo, voltage"):
        SimSpec.from_address(parse_port("sim:nicu?speed=2"))
    with pytest.raises(ConfigError, match="pybullet, kinematic"):
        SimSpec.from_address(parse_port("sim:nicu?physics=mujoco"))


def _args(**given: str | None) -> argparse.Namespace:
    return argparse.Namespace(**{"robot": None, "backend": None, "port": None, **given})


@pytest.mark.parametrize(
    ("given", "robot", "port"),
    [
        ({}, "nicu", "sim:nicu"),
        ({"backend": "sim", "robot": "suralp"}, "suralp", "sim:suralp"),
        ({"port": "sim:planar5?physics=kinematic"}, "planar5", "sim:planar5?physics=kinematic"),
        ({"backend": "serial", "port": "/dev/ttyUSB0"}, "nicu", "/dev/ttyUSB0"),
        ({"port": "/dev/ttyUSB0", "robot": "suralp"}, "suralp", "/dev/ttyUSB0"),
    ],
)
def test_backend_and_port_resolve_to_one_port(given: dict[str, str], robot: str, port: str) -> None:
    resolved_robot, resolved_port = robot_and_port(_args(**given))
    assert (resolved_robot.name, resolved_port) == (robot, port)


@pytest.mark.parametrize(
    ("given", "problem"),
    [
        ({"backend": "serial"}, "needs --port DEVICE"),
        ({"backend": "serial", "port": "sim:nicu"}, "needs a device"),
        ({"backend": "sim", "port": "/dev/ttyUSB0"}, "is a device"),
        ({"port": "sim:nicu", "robot": "suralp"}, "simulates 'nicu'"),
        ({"port": "sim:nicu?physics=fast"}, "physics"),
    ],
)
def test_contradicting_options_are_usage_errors(given: dict[str, str], problem: str) -> None:
    with pytest.raises(UsageError, match=problem):
        robot_and_port(_args(**given))


def _modules_after(statement: str, prefixes: tuple[str, ...]) -> list[str]:
    listing = f"sorted(m for m in sys.modules if m.startswith({prefixes}))"
    code = f"import sys; {statement}; print({listing})"
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    )
    return list(eval(result.stdout))


def test_importing_the_bus_loads_no_emulator() -> None:
    """``hal.bus`` pulls in dynamixel_sdk (and, through pyserial, termios) but neither the
    emulator nor PyBullet; the application loads the emulator only to open a sim: port."""
    assert _modules_after("import hal.bus", ("hal.virtual", "pybullet")) == []
    parser = "import nicu_arm.backends, nicu_arm.cli; nicu_arm.cli.build_parser()"
    assert _modules_after(parser, ("hal.virtual",)) == []


def test_a_slow_usb_latency_timer_is_reported_with_the_fix(tmp_path: Path) -> None:
    sysfs = tmp_path / "sysfs"
    (sysfs / "ttyUSB0").mkdir(parents=True)
    (sysfs / "ttyUSB0" / "latency_timer").write_text("16\n")
    advice = latency_timer_advice("/dev/ttyUSB0", sysfs)
    assert advice is not None
    assert (
        "16 ms" in advice and "echo 1 | sudo tee" in advice and 'ATTR{latency_timer}="1"' in advice
    )
    (sysfs / "ttyUSB0" / "latency_timer").write_text("1\n")
    assert latency_timer_advice("/dev/ttyUSB0", sysfs) is None
    assert latency_timer_advice("/dev/pts/3", sysfs) is None  # not a USB adapter
