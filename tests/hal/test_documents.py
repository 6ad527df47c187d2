"""Typed YAML documents: one loader for control tables, robot configs and calibrations."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import pytest
import yaml

from hal.errors import ConfigError
from hal.yaml_documents import load_document, parse_document
from nicu_arm.robot_config import load_robot, robot_config_path


@dataclass(frozen=True)
class Inner:
    size: int
    unit: Literal["mm", "deg"] = "mm"


@dataclass(frozen=True)
class Outer:
    name: str
    gain: float
    enabled: bool
    span: tuple[float, float] = field(metadata={"yaml": "span_deg"})
    items: list[Inner] = field(default_factory=list)
    table: dict[str, int] = field(default_factory=dict)
    note: str | None = None


def test_a_document_becomes_its_dataclass() -> None:
    raw = {
        "name": "a",
        "gain": 2,
        "enabled": True,
        "span_deg": [0, 1.5],
        "items": [{"size": 3}, {"size": 4, "unit": "deg"}],
        "table": {"x": 1},
    }
    parsed = parse_document(Outer, raw, "f.yaml")
    assert parsed == Outer("a", 2.0, True, (0.0, 1.5), [Inner(3), Inner(4, "deg")], {"x": 1})
    assert isinstance(parsed.gain, float)


@pytest.mark.parametrize(
    ("edit", "where", "problem"),
    [
        (lambda d: d.pop("gain"), "gain", "missing (expected float)"),
        (lambda d: d.update(gain=True), "gain", "expected float, got True"),
        (lambda d: d.update(enabled=1), "enabled", "expected true or false"),
        (lambda d: d.update(span_deg=[1, 2, 3]), "span_deg", "a list of 2"),
        (lambda d: d.update(items=[{"size": "big"}]), "items[0].size", "expected int"),
        (lambda d: d.update(items=[{"size": 1, "unit": "m"}]), "items[0].unit", "mm or deg"),
        (lambda d: d.update(table={"x": 1.5}), "table.x", "expected int"),
        (lambda d: d.update(gian=1), "gian", "unknown key; known: name, gain"),
        (lambda d: d.update(note=3), "note", "expected str, got 3"),
    ],
)
def test_mistakes_name_the_field(edit, where: str, problem: str) -> None:
    raw = {"name": "a", "gain": 1.0, "enabled": False, "span_deg": [0, 1]}
    edit(raw)
    with pytest.raises(ConfigError) as caught:
        parse_document(Outer, raw, "f.yaml")
    assert caught.value.field == where
    assert problem in caught.value.problem


def test_robot_config_rejects_unknown_keys_with_file_and_path(tmp_path: Path) -> None:
    document = yaml.safe_load(robot_config_path("nicu").read_text(encoding="utf-8"))
    document["urdf"] = str(load_robot("nicu").urdf_path)
    document["safety"]["max_tempreature_c"] = 60
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(document), encoding="utf-8")
    with pytest.raises(ConfigError) as caught:
        load_robot(path)
    assert caught.value.path == str(path)
    assert caught.value.field == "safety.max_tempreature_c"
    assert "unknown key" in caught.value.problem


def test_evaluation_is_a_typed_section() -> None:
    assert load_robot("suralp").evaluation.fixed_min_distance_m == 0.16
    assert load_robot("nicu").evaluation.fixed_max_points == 110


def test_load_document_reads_a_file(tmp_path: Path) -> None:
    path = tmp_path / "inner.yaml"
    path.write_text("size: 7\n", encoding="utf-8")
    assert load_document(Inner, path) == Inner(7)
