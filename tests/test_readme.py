"""The README is a front page that stays true: short, its test command is CI's, and its robots
table is the robot registry's."""

from __future__ import annotations

import re
from pathlib import Path

from nicu_arm.robot_config import known_robots, load_robot

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")


def _section(title: str) -> str:
    """The text of the README's ``## title`` section, up to the next ``## ``."""
    match = re.search(rf"^## {re.escape(title)}\n(.*?)(?=^## |\Z)", README, re.M | re.S)
    assert match, f"README has no section {title!r}"
    return match.group(1)


def _code_blocks(text: str) -> list[str]:
    return [block.strip() for block in re.findall(r"^```\n(.*?)^```", text, re.M | re.S)]


def test_the_readme_is_a_front_page() -> None:
    assert len(README.splitlines()) <= 250


def test_the_readme_test_command_is_exactly_what_ci_runs() -> None:
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    ci_command = next(line for line in ci.splitlines() if line.startswith("python3.11 -m venv"))
    first, tests = _code_blocks(_section("Two commands"))
    assert tests == ci_command
    assert "mkdocs build --strict" in tests and first.startswith("python3.11 -m venv .venv")


def test_the_robots_table_lists_every_robot_of_the_registry_as_configured() -> None:
    rows = [
        [cell.strip() for cell in line.strip("|").split("|")]
        for line in _section("Robots").splitlines()
        if line.startswith("| `")
    ]
    assert [row[0].strip("`") for row in rows] == known_robots()
    for name, protocol, servos, learned, _ in rows:
        robot = load_robot(name.strip("`"))
        assert float(protocol) == robot.bus.protocol, name
        assert servos == ", ".join(sorted({joint.model for joint in robot.joints})), name
        assert int(learned) == len(robot.learn_joints), name
