"""``nicu-arm scan`` and ``nicu-arm status`` in-process on ``sim:nicu``."""

from __future__ import annotations

import argparse
from pathlib import Path

import pytest
import yaml

from firmware_config import ROBOTS_DIR
from nicu_arm.cli import main
from nicu_arm.cli.scan import parse_ids

NICU_IDS = [11, 12, 13, 14, 15, 16]


def table_rows(text: str) -> list[list[str]]:
    """The rows below the header of a whitespace-separated table."""
    return [line.split() for line in text.strip().splitlines()[1:]]


@pytest.mark.parametrize(
    ("robot", "models", "numbers", "protocol"),
    [
        ("nicu", ("MX-64", "MX-28"), (310, 29), "1.0"),
        ("nicu-mx2", ("MX-64(2.0)", "MX-28(2.0)"), (311, 30), "2.0"),
    ],
)
def test_scan_finds_the_six_servos_at_1_mbps_only(
    robot: str,
    models: tuple[str, str],
    numbers: tuple[int, int],
    protocol: str,
    capsys: pytest.CaptureFixture[str],
) -> None:
    code = main(
        ["scan", "--port", f"sim:{robot}", "--baud", "57600", "1000000", "115200", "--ids", "0-30"]
    )
    out, err = capsys.readouterr()
    assert code == 0, err
    rows = table_rows(out)
    assert [int(r[0]) for r in rows] == NICU_IDS
    assert [r[1] for r in rows] == [models[0]] * 4 + [models[1]] * 2
    assert [int(r[2]) for r in rows] == [numbers[0]] * 4 + [numbers[1]] * 2
    assert {(r[4], r[5]) for r in rows} == {("1000000", protocol)}
    assert "186/186" in err  # tqdm progress on stderr: 31 IDs x 3 baud rates x 2 protocols


@pytest.mark.parametrize(("choice", "found"), [("1.0", "MX-64"), ("2.0", None), ("both", "MX-64")])
def test_scan_protocol_option(
    choice: str, found: str | None, capsys: pytest.CaptureFixture[str]
) -> None:
    code = main(
        ["scan", "--port", "sim:nicu", "--baud", "1000000", "--ids", "11", "--protocol", choice]
    )
    out, err = capsys.readouterr()
    if found is None:
        assert code == 1 and "Protocol 2" in err
    else:
        assert code == 0 and table_rows(out)[0][1] == found


def test_scan_default_range_and_bauds(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["scan", "--port", "sim:nicu"]) == 0
    out, _ = capsys.readouterr()
    assert [int(r[0]) for r in table_rows(out)] == NICU_IDS


def test_scan_with_nothing_found_exits_1(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["scan", "--port", "sim:nicu", "--baud", "57600", "--ids", "1-5"]) == 1
    _, err = capsys.readouterr()
    assert "no servo answered on sim:nicu" in err


def test_scan_of_a_missing_device_is_one_line_not_a_traceback(
    capsys: pytest.CaptureFixture[str],
) -> None:
    assert main(["scan", "--port", "/dev/does-not-exist", "--ids", "1"]) == 1
    _, err = capsys.readouterr()
    assert "nicu-arm scan: error:" in err and "Traceback" not in err


@pytest.mark.parametrize(
    ("text", "ids"),
    [("0-3", [0, 1, 2, 3]), ("11-16", NICU_IDS), ("1,3,10-12", [1, 3, 10, 11, 12]), ("5,5", [5])],
)
def test_parse_ids(text: str, ids: list[int]) -> None:
    assert parse_ids(text) == ids


@pytest.mark.parametrize("text", ["", "a-b", "0-254", "-1", "3-1"])
def test_parse_ids_rejects(text: str) -> None:
    with pytest.raises(argparse.ArgumentTypeError):
        parse_ids(text)


@pytest.mark.parametrize("robot", ["nicu", "nicu-mx2"])
def test_status_shows_every_servo(robot: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["status", "--port", f"sim:{robot}", "--robot", robot]) == 0
    out, _ = capsys.readouterr()
    rows = table_rows(out)
    assert [r[0] for r in rows] == [
        "arm_yaw",
        "shoulder_pitch",
        "shoulder_roll",
        "elbow",
        "wrist_roll",
        "gripper",
    ]
    assert [int(r[1]) for r in rows] == NICU_IDS
    assert [int(r[3]) for r in rows] == [2048, 2100, 1990, 2048, 2075, 2048]  # URDF zero
    assert rows[0][4] == "180.0"  # shaft degrees
    assert all(r[8] == "12.0" and r[9] == "30" and r[10] == "off" and r[11] == "-" for r in rows)


def test_status_reports_a_silent_servo_and_a_wrong_model(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    document = yaml.safe_load((ROBOTS_DIR / "nicu.yaml").read_text(encoding="utf-8"))
    document["joints"][5]["servo_id"] = 20  # nothing answers at 20 on sim:nicu
    document["joints"][4]["model"] = "MX-64"  # servo 15 is an MX-28
    robot = tmp_path / "nicu_changed.yaml"
    robot.write_text(yaml.safe_dump(document), encoding="utf-8")
    code = main(["status", "--port", "sim:nicu", "--robot", str(robot)])
    out, _ = capsys.readouterr()
    assert code == 1
    lines = {line.split()[0]: line for line in out.strip().splitlines()[1:]}
    assert "no answer at 1000000 bps" in lines["gripper"]
    assert "servo 15 is MX-28" in lines["wrist_roll"]
    assert lines["arm_yaw"].split()[3] == "2048"
