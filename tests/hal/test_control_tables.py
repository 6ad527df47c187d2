"""The packaged control tables agree with the reference pages (Protocol 1.0: dynamixel-mx.md,
2.0: dynamixel-p2.md) on every register's address, size and area, and the 1.0 page's access and
initial values, the 2.0 page's model figures; malformed YAML is rejected."""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pytest
from protocols import PROTOCOLS, models_of
from reference_pages import reference_page

from hal.control_table import (
    control_table,
    control_table_for_model_number,
    known_models,
    load_control_table,
)
from hal.errors import ConfigError

MX_REFERENCE = reference_page("dynamixel-mx.md")
P2_REFERENCE = reference_page("dynamixel-p2.md")
MX64_ONLY = {"current", "torque_control_mode_enable", "goal_torque"}
LOAD_REPORTING_LACK = {"current_limit", "goal_current"}
"""The 2.0 registers absent from models that report Present Load (MX-28(2.0), XL430)."""
P2_PAGE = pytest.mark.skipif(not P2_REFERENCE.is_file(), reason=f"no reference at {P2_REFERENCE}")


@dataclass(frozen=True)
class ReferenceRegister:
    """One register as a reference page lists it."""

    names: set[str]
    """The register names the page's title stands for (one of them is the table's)."""
    address: int
    size: int
    area: str
    access: str | None = None
    """R or RW, where the page gives it (1.0)."""
    initial: str | None = None
    """The initial value as the page writes it, where it gives one (1.0)."""


# -- the Protocol 1.0 page ------------------------------------------------------------------


def mx_reference_rows() -> list[dict[str, str]]:
    """Rows of the two control-table sections of the reference page."""
    rows = []
    for line in MX_REFERENCE.read_text(encoding="utf-8").splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 6 and cells[0].isdigit():
            address, size, name, access, initial, _ = cells
            rows.append(
                {
                    "address": address,
                    "size": size,
                    "name": name,
                    "access": access,
                    "initial": initial,
                }
            )
    return rows


def register_name(title: str) -> str:
    return re.sub(r"[^a-z0-9]+", "_", title.lower()).strip("_")


def expected_initial(text: str, model: str) -> int | None:
    if text == "= Max Torque":
        return 1023
    if "/" in text:  # "29 / 310" or "160 (MX-28) / 240 (MX-64)"
        first, second = (re.sub(r"\(.*?\)", "", part).strip() for part in text.split("/"))
        return int(first if model == "MX-28" else second)
    return int(text) if text.isdigit() else None


def mx_reference_registers() -> list[ReferenceRegister]:
    """The 1.0 page's registers (EEPROM below address 24)."""
    return [
        ReferenceRegister(
            names={register_name(row["name"])},
            address=int(row["address"]),
            size=int(row["size"]),
            area="eeprom" if int(row["address"]) < 24 else "ram",
            access=row["access"],
            initial=row["initial"],
        )
        for row in mx_reference_rows()
    ]


# -- the Protocol 2.0 page ------------------------------------------------------------------


def _section(title: str) -> str:
    text = P2_REFERENCE.read_text(encoding="utf-8")
    start = text.index(f"## {title}")
    end = text.find("\n## ", start + 1)
    return text[start:end]


def _names(title: str, count: int) -> list[set[str]]:
    """The register names a reference title stands for, one set of spellings per address:
    ``Max/Min Voltage Limit`` with two addresses is max_voltage_limit, min_voltage_limit;
    ``Present Current/Load`` with one is either present_current or present_load."""
    words = title.lower().split()
    slashed = [i for i, w in enumerate(words) if "/" in w]
    if not slashed:
        return [{"_".join(words)}]
    at = slashed[0]
    options = words[at].split("/")
    spelled = [
        " ".join([*words[:at], option, *words[at + 1 :]]).replace(" ", "_") for option in options
    ]
    return [set(spelled)] if count == 1 else [{name} for name in spelled]


def p2_reference_registers() -> list[ReferenceRegister]:
    """(names, address, size, area) of every register the reference page lists."""
    found = []
    text = _section("Control-table addresses shared by these models")
    ram_at = text.index("RAM:")
    pattern = re.compile(r"([A-Z][A-Za-z/\s]*?)\s(\d+(?:/\d+)*) \[(\d)\]")
    for match in pattern.finditer(text):
        title = " ".join(match.group(1).split())
        addresses, size = match.group(2).split("/"), int(match.group(3))
        title = title.removeprefix("EEPROM: ").removeprefix("RAM: ")
        area = "ram" if match.start() > ram_at else "eeprom"
        for names, address in zip(_names(title, len(addresses)), addresses, strict=True):
            found.append(ReferenceRegister(names, int(address), size, area))
    return found


def p2_model_rows() -> dict[str, list[str]]:
    rows = {}
    for line in _section("Models").splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 6 and cells[1].isdigit():
            rows[cells[0]] = cells
    return rows


@dataclass(frozen=True)
class Page:
    """A protocol's reference page and how many registers it lists."""

    path: Path
    registers: Callable[[], list[ReferenceRegister]]
    at_least: int
    exactly: int | None = None


PAGES = {
    1.0: Page(MX_REFERENCE, mx_reference_registers, 38, 38),  # 16 EEPROM + 22 RAM rows
    2.0: Page(P2_REFERENCE, p2_reference_registers, 35),
}


def page_of(protocol: float) -> Page:
    page = PAGES[protocol]
    if not page.path.is_file():
        pytest.skip(f"reference page not found at {page.path}")
    return page


# -- both protocols -------------------------------------------------------------------------


@pytest.mark.parametrize("model", known_models())
def test_each_model_number_finds_its_table(model: str) -> None:
    table = control_table(model)
    assert control_table_for_model_number(table.model_number) is table
    assert table.protocol in PROTOCOLS


@pytest.mark.parametrize("protocol", PROTOCOLS)
def test_the_reference_lists_what_the_tables_are_checked_against(protocol: float) -> None:
    page = page_of(protocol)
    registers = page.registers()
    assert len(registers) >= page.at_least
    if page.exactly is not None:
        assert len(registers) == page.exactly


@pytest.mark.parametrize(
    ("protocol", "model"), [(p, model) for p in PROTOCOLS for model in models_of(p)]
)
def test_every_reference_register_is_in_the_table(protocol: float, model: str) -> None:
    table = control_table(model)
    assert table.protocol == protocol
    for reference in page_of(protocol).registers():
        present = [name for name in reference.names if name in table]
        if protocol == 1.0 and model == "MX-28" and reference.names & MX64_ONLY:
            assert not present, reference.names
            continue
        if protocol == 2.0 and not present and reference.names & LOAD_REPORTING_LACK:
            continue  # checked by test_model_figures
        assert present, f"{model}: none of {reference.names}"
        register, name = table[present[0]], present[0]
        assert (register.address, register.size, register.area) == (
            reference.address,
            reference.size,
            reference.area,
        ), name
        if reference.access is not None:  # Current: writable on MX-64
            access = "RW" if reference.access == "R(W)" else reference.access
            assert register.access == access, name
        if reference.initial is not None:
            initial = expected_initial(reference.initial, model)
            if initial is not None:
                assert register.initial == initial, name


# -- Protocol 1.0 only ----------------------------------------------------------------------


def test_models_and_numbers() -> None:
    assert {"MX-28", "MX-64"} <= set(known_models())
    assert control_table("MX-64").model_number == 310
    assert control_table("MX-28").model_number == 29
    assert control_table_for_model_number(310) is control_table("MX-64")
    assert control_table_for_model_number(12) is None


def test_key_registers_without_the_reference_page() -> None:
    mx64 = control_table("MX-64")
    assert (mx64["goal_position"].address, mx64["goal_position"].size) == (30, 2)
    assert (mx64["present_load"].address, mx64["present_load"].size) == (40, 2)
    assert mx64["return_delay_time"].initial == 250
    assert mx64["max_voltage_limit"].initial == 240
    assert control_table("MX-28")["max_voltage_limit"].initial == 160
    assert mx64["present_position"].valid_range is None
    assert not mx64["present_position"].writable
    assert mx64["multi_turn_offset"].signed


@pytest.mark.parametrize(
    ("edit", "field", "problem"),
    [
        (lambda t: t.replace("model_number: 29\n", ""), "model_number", "missing"),
        (
            lambda t: t.replace("address: 30, size: 2", "address: 30, size: two"),
            "registers[21].size",
            "expected int",
        ),
        (
            lambda t: t.replace("ccw_angle_limit, address: 8", "ccw_angle_limit, address: 7"),
            "registers[6].address",
            "overlaps",
        ),
        (
            lambda t: t.replace("access: RW, area: ram", "access: W, area: ram", 1),
            "registers[16].access",
            "expected R or RW",
        ),
        (
            lambda t: t.replace(', unit: "tick", description: "Lowest', ', description: "Lowest'),
            "registers[5].unit",
            "missing",
        ),
    ],
)
def test_invalid_yaml_names_file_and_field(tmp_path: Path, edit, field: str, problem: str) -> None:
    original = Path(control_table("MX-28").source).read_text(encoding="utf-8")
    path = tmp_path / "bad.yaml"
    path.write_text(edit(original), encoding="utf-8")
    with pytest.raises(ConfigError) as caught:
        load_control_table(path)
    assert caught.value.path == str(path)
    assert caught.value.field == field
    assert problem in caught.value.problem
    assert str(path) in str(caught.value)


def test_unreadable_and_non_yaml_files(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="cannot read"):
        load_control_table(tmp_path / "missing.yaml")
    broken = tmp_path / "broken.yaml"
    broken.write_text("registers: [\n", encoding="utf-8")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_control_table(broken)


# -- Protocol 2.0 only ----------------------------------------------------------------------


@P2_PAGE
@pytest.mark.parametrize("model", models_of(2.0))
def test_model_figures(model: str) -> None:
    _, number, meaning, unit, stall, speed = p2_model_rows()[model]
    table = control_table(model)
    assert table.model_number == int(number)
    assert control_table_for_model_number(int(number)) is table
    at_126 = table.register_at(126)
    assert at_126 is not None and at_126.signed
    if meaning.startswith("Present Load"):
        assert at_126.name == "present_load" and at_126.unit == "0.1 %"
        assert "current_limit" not in table and "goal_current" not in table
    else:
        assert at_126.name == "present_current" and at_126.unit == unit
        assert table["current_limit"].address == 38 and table["goal_current"].address == 102
    assert table.physical.stall_torque_nm == float(stall.split()[0])
    assert table.physical.no_load_speed_rpm == float(speed.split()[0])
    assert table.physical.speed_unit_rpm == 0.229
    assert table.physical.ticks_per_revolution == 4096
