"""What the command line says about itself: the top help names every servo family it drives, and
a robot it does not know is a usage error (exit 2) that names the robots it knows."""

from __future__ import annotations

import re

import pytest

from hal.control_table import control_table, known_models
from nicu_arm.cli import EXIT_USAGE, build_parser, main
from nicu_arm.robot_config import known_robots


def test_the_top_help_names_each_servo_family_with_its_protocol() -> None:
    description = " ".join(build_parser().format_help().split())
    assert "MX arm" not in description
    for model in known_models():
        if model.endswith("(2.0)"):
            family = "MX(2.0)"
        else:
            family = "MX series" if model.startswith("MX") else "X series"
        protocol = f"Protocol {control_table(model).protocol:.1f}"
        where = re.search(rf"(?<!\w){re.escape(family)}", description)
        assert where is not None, (model, description)
        assert protocol in description[where.start() : where.start() + 40], (model, description)


@pytest.mark.parametrize(
    "argv",
    [
        ["status", "--robot", "no-such-arm"],
        ["babble", "--robot", "no-such-arm"],
        ["sweep", "--robot", "no-such-arm", "--out", "study", "--grid", "hidden=1"],
        ["reach", "0.2", "0", "0.2", "--port", "sim:no-such-arm"],
        ["virtual-bus", "--port", "sim:no-such-arm"],
    ],
)
def test_an_unknown_robot_is_a_usage_error_naming_the_known_robots(
    argv: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(argv) == EXIT_USAGE
    error = capsys.readouterr().err
    assert "unknown robot 'no-such-arm'" in error
    assert f"known robots: {', '.join(known_robots())}" in error
