"""The product's import graph: no module imports itself round a circle, and each layer imports
only the layers below it (DESIGN: hal never imports nicu_arm; the simulator imports hal and the
foundation modules of nicu_arm only). Every import counts, at the top of a module, inside a
function or under ``TYPE_CHECKING``: a circle through any of them is still a circle to read."""

from __future__ import annotations

import ast
from collections.abc import Iterator
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PACKAGES = ("hal", "nicu_arm", "tools")
SIMULATOR_MAY_IMPORT = (
    "hal",
    "nicu_arm.simulator",
    "nicu_arm.errors",
    "nicu_arm.robot_config",
    "nicu_arm.kinematics",
    "nicu_arm.camera_config",
    "urdf",
    "firmware_config",
)


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _modules() -> dict[str, Path]:
    return {
        _module_name(path): path
        for package in PACKAGES
        for path in sorted((ROOT / package).rglob("*.py"))
    }


def _imported(name: str, path: Path, known: set[str]) -> Iterator[str]:
    """The project modules that module ``name`` (at ``path``) imports."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, base] if base else anchor)
            targets = [f"{base}.{alias.name}" for alias in node.names] + [base]
        else:
            continue
        for target in targets:
            while target and target not in known:
                target = target.rpartition(".")[0]
            if target and target != name:
                yield target


def _graph() -> dict[str, set[str]]:
    modules = _modules()
    known = set(modules)
    graph = {name: set(_imported(name, path, known)) for name, path in modules.items()}
    # a package's __init__ is not an edge to its own modules' importers: importing
    # ``a.b`` runs ``a/__init__`` first, which is no dependency of ``a.b`` on ``a``'s contents
    for name, targets in graph.items():
        targets.difference_update({parent for parent in targets if name.startswith(parent + ".")})
    return graph


def _circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for target in graph[node]:
            if target not in index:
                visit(target)
                low[node] = min(low[node], low[target])
            elif target in on_stack:
                low[node] = min(low[node], index[target])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                component.append(member)
                if member == node:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return found


def test_no_module_imports_itself_round_a_circle() -> None:
    assert _circles(_graph()) == []


def test_the_circle_finder_finds_a_circle() -> None:
    assert _circles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def _importers_of(prefix: str, graph: dict[str, set[str]], importer: str) -> set[str]:
    return {
        target
        for name, targets in graph.items()
        if name == importer or name.startswith(importer + ".")
        for target in targets
        if target == prefix or target.startswith(prefix + ".")
    }


def test_hal_never_imports_nicu_arm_or_tools() -> None:
    graph = _graph()
    assert _importers_of("nicu_arm", graph, "hal") == set()
    assert _importers_of("tools", graph, "hal") == set()


@pytest.mark.parametrize("target", ["nicu_arm", "tools"])
def test_the_simulator_imports_only_hal_and_the_foundation(target: str) -> None:
    graph = _graph()
    imported = _importers_of(target, graph, "nicu_arm.simulator")
    assert {name for name in imported if not name.startswith(SIMULATOR_MAY_IMPORT)} == set()


def test_the_servo_emulator_leaves_pybullet_to_the_simulator() -> None:
    for path in sorted((ROOT / "hal").rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        names = {
            alias.name.split(".")[0]
            for node in ast.walk(tree)
            if isinstance(node, ast.Import | ast.ImportFrom)
            for alias in (
                node.names if isinstance(node, ast.Import) else [ast.alias(node.module or "")]
            )
        }
        assert "pybullet" not in names, path
