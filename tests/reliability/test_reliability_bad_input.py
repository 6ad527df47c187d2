"""Bad input: every case is one line on stderr and a non-zero exit, never a traceback."""

from __future__ import annotations

import errno
import os
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
import serial
import yaml

from firmware_config import ROBOTS_DIR
from hal.virtual.pty_server import PtyServer
from nicu_arm.calibration import nominal_sim_calibration
from nicu_arm.cli import main
from nicu_arm.learning.model import load_model
from nicu_arm.learning.storage import write_npz
from nicu_arm.robot_config import load_robot
from nicu_arm.simulator.hardware import build_kinematic_bus


def one_line_error(capsys: pytest.CaptureFixture[str], code: int, *expected: str) -> str:
    """Assert a non-zero ``code``, one error line on stderr (and at most a hint line after it),
    the two holding every ``expected``; the error line is returned."""
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    assert code != 0
    assert "Traceback" not in err
    assert 1 <= len(lines) <= 2 and ": error: " in lines[0], err
    assert len(lines) == 1 or ": hint: " in lines[1], err
    for text in expected:
        assert text in err, err
    return lines[0]


def nicu_document() -> dict[str, object]:
    document = yaml.safe_load((ROBOTS_DIR / "nicu.yaml").read_text())
    assert isinstance(document, dict)
    return document


def write_robot(tmp_path: Path, document: object, name: str = "robot.yaml") -> Path:
    path = tmp_path / name
    path.write_text(yaml.safe_dump(document) if not isinstance(document, str) else document)
    return path


# -- configuration files -------------------------------------------------------------------------


def test_yaml_that_does_not_parse(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = write_robot(tmp_path, "name: nicu\njoints: [\n  - {name: a\n")
    code = main(["status", "--robot", str(path), "--port", "sim:nicu"])
    one_line_error(capsys, code, str(path), "not valid YAML at line 3")


def test_yaml_missing_a_field_names_file_field_and_expectation(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    document = nicu_document()
    del document["safety"]["max_temperature_c"]  # type: ignore[attr-defined]
    path = write_robot(tmp_path, document)
    code = main(["babble", "--robot", str(path), "--samples", "5"])
    one_line_error(capsys, code, str(path), "safety.max_temperature_c", "missing (expected")


def test_yaml_with_a_wrong_type(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    document = nicu_document()
    document["joints"][1]["servo_id"] = "twelve"  # type: ignore[index]
    path = write_robot(tmp_path, document)
    code = main(["reach", "0.1", "0", "0", "--robot", str(path)])
    one_line_error(capsys, code, str(path), "joints[1].servo_id", "expected int")


def test_an_incomplete_calibration_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    document = nominal_sim_calibration(load_robot("nicu")).to_document()
    del document["joints"]["elbow"]["zero_tick"]  # type: ignore[index]
    path = tmp_path / "cal.yaml"
    path.write_text(yaml.safe_dump(document))
    code = main(["babble", "--samples", "5", "--calibration", str(path)])
    one_line_error(capsys, code, str(path), "joints.elbow.zero_tick", "missing (expected int)")


def test_an_unknown_robot(capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["babble", "--robot", "r2d2"])
    one_line_error(capsys, code, "r2d2", "unknown robot", "nicu")


def test_a_malformed_fault_spec(capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["babble", "--faults", "drop=lots"])
    one_line_error(capsys, code, "drop", "expected a probability")


# -- weights -------------------------------------------------------------------------------------


def test_weights_of_another_robot(nicu_weights: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["reach", "0.3", "0", "0", "--robot", "suralp", "--weights", str(nicu_weights)])
    one_line_error(capsys, code, "weights are for robot 'nicu', not 'suralp'")


@pytest.mark.parametrize("keep", [0.0, 0.1, 0.5, 0.99])
def test_a_truncated_weights_file(
    nicu_weights: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str], keep: float
) -> None:
    data = nicu_weights.read_bytes()
    truncated = tmp_path / "weights.npz"
    truncated.write_bytes(data[: int(len(data) * keep)])
    code = main(["reach", "0.15", "-0.15", "0.0", "--weights", str(truncated)])
    one_line_error(capsys, code, str(truncated), "truncated or corrupt")


def test_a_weights_file_with_one_byte_flipped(
    nicu_weights: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """The arrays are stored uncompressed; each one's CRC still finds a changed byte."""
    data = bytearray(nicu_weights.read_bytes())
    data[len(data) // 2] ^= 0x10
    flipped = tmp_path / "weights.npz"
    flipped.write_bytes(bytes(data))
    code = main(["reach", "0.15", "-0.15", "0.0", "--weights", str(flipped)])
    one_line_error(capsys, code, str(flipped), "truncated or corrupt")


def test_weights_never_load_through_pickle(tmp_path: Path) -> None:
    path = tmp_path / "pickled.npz"
    np.savez(
        path,
        __meta__=np.array('{"format": "nicu-arm-ik-model/1"}'),
        **{"net/W0": np.array([{"evil": 1}], dtype=object)},
    )
    with pytest.raises(ValueError, match=r"truncated or corrupt.*allow_pickle"):
        load_model(path)


def test_weights_that_do_not_fit_their_network(
    nicu_weights: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from nicu_arm.learning.storage import read_npz

    arrays, meta = read_npz(nicu_weights)
    arrays = {k: v for k, v in arrays.items() if k != "net/W0"}
    path = write_npz(tmp_path / "weights.npz", arrays, meta)
    code = main(["reach", "0.15", "-0.15", "0.0", "--weights", str(path)])
    one_line_error(capsys, code, str(path), "network")


def test_a_missing_weights_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["reach", "0.1", "0", "0", "--weights", str(tmp_path / "nope.npz")])
    one_line_error(capsys, code, "nope.npz", "no such file")


def test_a_truncated_checkpoint_on_resume(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "run"
    out.mkdir()
    (out / "checkpoint.npz").write_bytes(b"PK\x03\x04 not much")
    code = main(["babble", "--resume", "--out", str(out), "--samples", "5"])
    one_line_error(capsys, code, "checkpoint.npz", "truncated or corrupt")


# -- goals ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("goal", [["nan", "0", "0"], ["0.1", "inf", "0"], ["--", "0", "0", "-inf"]])
def test_non_finite_goals(goal: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["reach", *goal])
    one_line_error(capsys, code, "finite")


def test_a_non_numeric_goal(capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["reach", "0.1", "left", "0"])
    assert code == 2
    one_line_error(capsys, code, "invalid float value: 'left'", "--help")


def test_a_goal_file_with_nan(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    goals = tmp_path / "goals.csv"
    goals.write_text("0.1,0,0\nnan,0,0\n")
    code = main(["reach", "--file", str(goals)])
    one_line_error(capsys, code, f"{goals}:2", "finite")


def test_an_unknown_option(capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["babble", "--samplez", "3"])
    one_line_error(capsys, code, "unrecognized arguments: --samplez")


# -- ports, baud rates, servos --------------------------------------------------------------------


def test_a_missing_port(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    missing = str(tmp_path / "ttyUSB9")
    code = main(["status", "--port", missing])
    one_line_error(capsys, code, f"no serial device {missing}", "nicu-arm scan")


def test_a_missing_port_for_the_serial_backend(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    document = nominal_sim_calibration(load_robot("nicu")).to_document()
    calibration = tmp_path / "cal.yaml"
    calibration.write_text(yaml.safe_dump(document))
    code = main(
        [
            "babble",
            "--backend",
            "serial",
            "--port",
            str(tmp_path / "ttyUSB9"),
            "--calibration",
            str(calibration),
            "--samples",
            "3",
        ]
    )
    one_line_error(capsys, code, "no serial device")


def test_a_port_without_permission(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """As root a chmod 000 device opens anyway, so then serial.Serial is made to fail the way
    pyserial does on EACCES (SerialException(errno, 'could not open port ...'))."""
    device = tmp_path / "ttyUSB0"
    device.touch()
    device.chmod(0)
    if os.geteuid() == 0:

        def refuse(self: serial.Serial) -> None:
            raise serial.SerialException(
                errno.EACCES, f"could not open port {self.port}: [Errno 13] Permission denied"
            )

        monkeypatch.setattr(serial.Serial, "open", refuse)
    code = main(["status", "--port", str(device)])
    one_line_error(capsys, code, f"permission denied opening {device}", "dialout")


def test_the_wrong_baud_rate_suggests_a_scan(capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["status", "--port", "sim:nicu", "--baud", "57600"])
    one_line_error(capsys, code, "answered at 57600 bps", "nicu-arm scan --port sim:nicu")


@pytest.fixture
def nicu_on_a_pty() -> Iterator[str]:
    with PtyServer(build_kinematic_bus(load_robot("nicu"))) as server:
        yield server.path


def test_a_servo_of_the_wrong_model_at_an_id(
    nicu_on_a_pty: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    document = nicu_document()
    document["joints"][5]["model"] = "MX-64"  # type: ignore[index]  # the gripper is an MX-28
    document["urdf"] = str(load_robot("nicu").urdf_path)
    robot = write_robot(tmp_path, document)
    calibration = tmp_path / "cal.yaml"
    calibration.write_text(
        yaml.safe_dump(nominal_sim_calibration(load_robot("nicu")).to_document())
    )
    code = main(
        [
            "babble",
            "--backend",
            "serial",
            "--port",
            nicu_on_a_pty,
            "--robot",
            str(robot),
            "--calibration",
            str(calibration),
            "--samples",
            "3",
        ]
    )
    one_line_error(capsys, code, "servo 16 is MX-28", "expected MX-64")


def test_the_pty_is_private(nicu_on_a_pty: str) -> None:
    assert os.stat(nicu_on_a_pty).st_mode & 0o777 == 0o600
