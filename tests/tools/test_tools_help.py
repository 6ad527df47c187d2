"""Every tool's ``--help`` says what it does in whole sentences and explains every option."""

from __future__ import annotations

import argparse
import importlib
import sys
from pathlib import Path
from types import ModuleType

import pytest

ROOT = Path(__file__).resolve().parents[2]
TOOLS = sorted(
    path.stem for path in (ROOT / "tools").glob("*.py") if "def main(" in path.read_text()
)


def _tool(name: str, monkeypatch: pytest.MonkeyPatch) -> ModuleType:
    monkeypatch.syspath_prepend(str(ROOT))  # tools/ runs from the repository root
    return importlib.import_module(f"tools.{name}")


def _parser(module: ModuleType, monkeypatch: pytest.MonkeyPatch) -> argparse.ArgumentParser:
    """The parser ``module.main`` builds, caught when it parses."""
    built: list[argparse.ArgumentParser] = []

    def catch(self: argparse.ArgumentParser, *args: object, **kwargs: object) -> None:
        built.append(self)
        raise SystemExit(0)

    monkeypatch.setattr(argparse.ArgumentParser, "parse_args", catch)
    monkeypatch.setattr(sys, "argv", [module.__name__])
    with pytest.raises(SystemExit):
        module.main()
    return built[0]


def test_every_tool_with_a_command_line_is_checked() -> None:
    assert {"goals", "reproduce_thesis", "bench_babble", "soak"} <= set(TOOLS)


@pytest.mark.parametrize("name", TOOLS)
def test_the_description_is_the_docstring_s_whole_first_paragraph(
    name: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    module = _tool(name, monkeypatch)
    parser = _parser(module, monkeypatch)
    assert module.__doc__ is not None
    first_paragraph = module.__doc__.strip().split("\n\n")[0]
    assert parser.description == " ".join(first_paragraph.split()).replace("``", "`")
    assert parser.description.endswith((".", ":")), parser.description


@pytest.mark.parametrize("name", TOOLS)
def test_every_option_says_what_it_is(name: str, monkeypatch: pytest.MonkeyPatch) -> None:
    parser = _parser(_tool(name, monkeypatch), monkeypatch)
    silent = [a.dest for a in parser._actions if not a.help]
    assert silent == []
