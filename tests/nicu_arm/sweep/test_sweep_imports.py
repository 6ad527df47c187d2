"""No sweep module imports itself back through others, not even for type checking only."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import nicu_arm

ROOT = Path(nicu_arm.__file__).parent.parent


def _module_name(path: Path) -> str:
    name = ".".join(path.relative_to(ROOT).with_suffix("").parts)
    return name.removesuffix(".__init__")


def _imports() -> dict[str, set[str]]:
    """Project module -> the project modules it imports anywhere in its text."""
    paths = [*ROOT.glob("nicu_arm/**/*.py"), *ROOT.glob("hal/**/*.py")]
    modules = {_module_name(p): p for p in paths}
    graph: dict[str, set[str]] = {}
    for name, path in modules.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        found: set[str] = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                found.update(alias.name for alias in node.names)
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    parts = package.split(".")[: len(package.split(".")) - node.level + 1]
                    base = ".".join([*parts, base] if base else parts)
                found.add(base)
                found.update(f"{base}.{alias.name}" for alias in node.names)
        graph[name] = {m for m in found if m in modules and m != name}
    return graph


GRAPH = _imports()
SWEEP = sorted(m for m in GRAPH if m.startswith("nicu_arm.sweep") or m == "nicu_arm.cli.sweep")


@pytest.mark.parametrize("module", SWEEP)
def test_no_import_circle_through(module: str) -> None:
    seen: set[str] = set()
    todo = list(GRAPH[module])
    while todo:
        current = todo.pop()
        if current not in seen:
            seen.add(current)
            todo.extend(GRAPH[current])
    assert module not in seen, f"{module} imports itself back"


def test_the_graph_sees_type_checking_imports() -> None:
    assert "nicu_arm.sweep.study" in GRAPH["nicu_arm.cli.sweep"]  # under TYPE_CHECKING there
