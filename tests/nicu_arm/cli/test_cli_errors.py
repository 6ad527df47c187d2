"""Exit codes and messages: usage errors exit 2, other failures 1, with a hint what to run."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from nicu_arm.cli import EXIT_FAILURE, EXIT_USAGE, main


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["babble", "--samples", "0"], "--samples must be at least 1"),
        (["babble", "--backend", "serial"], "--backend serial needs --port DEVICE"),
        (["babble", "--faults", "drop=0.1", "--port", "/dev/ttyUSB0"], "--faults needs"),
        (["status", "--backend", "sim", "--port", "/dev/ttyUSB0"], "is a device"),
        (["scan", "--port", "sim:nicu?physics=fast"], "physics"),
        (["reach", "0.1", "0", "0", "--port", "sim:nicu", "--robot", "suralp"], "simulates"),
        (["virtual-bus", "--port", "sim:nicu", "--physics", "kinematic"], "not both"),
        (["virtual-bus", "--port", "sim:nicu", "--reality-gap", "links=0.01"], "not both"),
        (["virtual-bus", "--physics", "kinematic", "--reality-gap", "links=0.01"], "pybullet"),
    ],
)
def test_usage_errors_exit_2(
    argv: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(argv) == EXIT_USAGE
    err = capsys.readouterr().err
    assert f"nicu-arm {argv[0]}: error: " in err and message in err


def test_a_failure_exits_1_with_a_hint_naming_the_command(
    capsys: pytest.CaptureFixture[str],
) -> None:
    code = main(["status", "--port", "sim:nicu?physics=kinematic", "--baud", "57600"])
    assert code == EXIT_FAILURE
    error, hint = capsys.readouterr().err.splitlines()
    assert error.startswith("nicu-arm status: error: no servo of 'nicu' answered at 57600 bps")
    assert hint == (
        "nicu-arm status: hint: find the servos and their baud rate with "
        "`nicu-arm scan --port sim:nicu?physics=kinematic`"
    )


def test_every_command_takes_the_same_port_options() -> None:
    from nicu_arm.cli import build_parser

    parser = build_parser()
    commands = parser._subparsers._group_actions[0].choices  # type: ignore[union-attr]
    for name in ("babble", "reach", "calibrate", "scan", "status", "configure"):
        options = {o for action in commands[name]._actions for o in action.option_strings}
        assert {"--port", "--backend", "--robot"} <= options, name
    assert "--port" in {o for a in commands["virtual-bus"]._actions for o in a.option_strings}


@pytest.mark.slow
def test_a_reader_that_goes_away_ends_the_command_quietly(tmp_path: Path) -> None:
    """`nicu-arm status | head -1`: no traceback when the pipe closes early."""
    reader = subprocess.Popen([sys.executable, "-c", "pass"], stdin=subprocess.PIPE)
    reader.wait(timeout=30)  # the reading end is gone before anything is written
    assert reader.stdin is not None
    env = {**os.environ, "NICU_ARM_HOME": str(tmp_path)}
    result = subprocess.run(
        [sys.executable, "-m", "nicu_arm", "status", "--port", "sim:nicu?physics=kinematic"],
        stdout=reader.stdin,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        timeout=120,
    )
    reader.stdin.close()
    assert "Traceback" not in result.stderr, result.stderr
    assert result.returncode == 141
