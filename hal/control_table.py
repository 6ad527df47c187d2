"""Dynamixel control tables, loaded from the YAML files in ``firmware_config/control_tables``.

A :class:`ControlTable` is the model's register map (Protocol 1.0 or 2.0): name, address, size in
bytes, access, EEPROM or RAM, power-on value, valid write range and unit of every register, plus the
servo's physical figures (stall torque, no-load speed). Both the client drivers and the virtual
servos read the same table, so an address lives in exactly one place.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cache
from itertools import pairwise
from pathlib import Path
from typing import Literal

from firmware_config import CONTROL_TABLES_DIR
from hal.errors import ConfigError
from hal.yaml_documents import load_document

__all__ = [
    "ControlTable",
    "Register",
    "ServoPhysics",
    "control_table",
    "control_table_for_model_number",
    "known_models",
    "load_control_table",
]

Access = Literal["R", "RW"]
Area = Literal["eeprom", "ram"]


@dataclass(frozen=True)
class Register:
    """One entry of a control table.

    ``initial`` is the value after power-on (None: the servo sets it at run time, like Present
    Position). ``valid_range`` is the inclusive range a WRITE accepts (None for read-only
    registers). Values of ``signed`` registers are two's complement on the wire.
    """

    name: str
    address: int
    size: int
    access: Access
    area: Area
    initial: int | None
    valid_range: tuple[int, int] | None = field(metadata={"yaml": "range"})
    unit: str
    signed: bool = False
    description: str = ""

    @property
    def writable(self) -> bool:
        return self.access == "RW"

    @property
    def end(self) -> int:
        """One past the last address the register occupies."""
        return self.address + self.size


@dataclass(frozen=True)
class ServoPhysics:
    """Physical figures of a servo model at 12 V."""

    stall_torque_nm: float
    no_load_speed_rpm: float
    gear_ratio: float
    mass_kg: float
    ticks_per_revolution: int
    speed_unit_rpm: float


@dataclass(frozen=True)
class ControlTable:
    """The register map of one servo model."""

    model: str
    model_number: int
    protocol: float
    physical: ServoPhysics
    registers: tuple[Register, ...]
    source: str

    def __post_init__(self) -> None:
        object.__setattr__(self, "_by_name", {r.name: r for r in self.registers})

    def __getitem__(self, name: str) -> Register:
        by_name: dict[str, Register] = self._by_name  # type: ignore[attr-defined]
        try:
            return by_name[name]
        except KeyError:
            raise KeyError(
                f"{self.model} has no register {name!r}; known: {', '.join(by_name)}"
            ) from None

    def __contains__(self, name: object) -> bool:
        return name in self._by_name  # type: ignore[attr-defined]

    @property
    def size(self) -> int:
        """One past the highest address of the table."""
        return max(r.end for r in self.registers)

    def register_at(self, address: int) -> Register | None:
        """The register that starts at ``address``, if any."""
        for register in self.registers:
            if register.address == address:
                return register
        return None


@dataclass(frozen=True)
class _TableDocument:
    """A control-table YAML file as written (see ``firmware_config/control_tables``)."""

    model: str
    model_number: int
    protocol: float
    physical: ServoPhysics
    registers: tuple[Register, ...]


def _check_register(register: Register, path: str, index: int) -> None:
    where = f"registers[{index}]."
    if register.size not in (1, 2, 4):
        raise ConfigError(path, f"{where}size", f"expected 1, 2 or 4 bytes, got {register.size}")
    if register.address < 0:
        raise ConfigError(path, f"{where}address", f"must be >= 0, got {register.address}")
    if register.valid_range is not None and register.valid_range[0] > register.valid_range[1]:
        raise ConfigError(path, f"{where}range", f"expected [min, max], got {register.valid_range}")
    if register.writable and register.valid_range is None:
        raise ConfigError(path, f"{where}range", "a writable register needs a [min, max] range")


def load_control_table(path: str | Path) -> ControlTable:
    """Load and validate one control-table YAML file.

    Raises :class:`ConfigError` naming the file and the field for a missing field, a value of the
    wrong type, an unknown key, a duplicate name, or two registers whose address ranges overlap.
    """
    path_text = str(path)
    document = load_document(_TableDocument, path)
    registers = document.registers
    seen: dict[str, int] = {}
    for index, register in enumerate(registers):
        _check_register(register, path_text, index)
        if register.name in seen:
            raise ConfigError(
                path_text,
                f"registers[{index}].name",
                f"duplicate name {register.name!r} (also registers[{seen[register.name]}])",
            )
        seen[register.name] = index
    by_address = sorted(enumerate(registers), key=lambda item: item[1].address)
    for (_, lower), (index, upper) in pairwise(by_address):
        if upper.address < lower.end:
            raise ConfigError(
                path_text,
                f"registers[{index}].address",
                f"{upper.name} at {upper.address} overlaps {lower.name} "
                f"({lower.address}..{lower.end - 1})",
            )
    return ControlTable(
        model=document.model,
        model_number=document.model_number,
        protocol=document.protocol,
        physical=document.physical,
        registers=registers,
        source=path_text,
    )


@cache
def _packaged_tables() -> dict[str, ControlTable]:
    tables = [load_control_table(p) for p in sorted(CONTROL_TABLES_DIR.glob("*.yaml"))]
    return {table.model: table for table in tables}


def known_models() -> list[str]:
    """Model names with a packaged control table, e.g. ``["MX-28", "MX-64"]``."""
    return sorted(_packaged_tables())


def control_table(model: str) -> ControlTable:
    """The packaged control table of ``model`` (``"MX-64"`` or ``"MX-28"``)."""
    tables = _packaged_tables()
    try:
        return tables[model]
    except KeyError:
        raise KeyError(
            f"no control table for model {model!r}; known models: {', '.join(sorted(tables))}"
        ) from None


def control_table_for_model_number(
    model_number: int, protocol: float | None = None
) -> ControlTable | None:
    """The packaged control table whose Model Number is ``model_number`` (and whose protocol is
    ``protocol``, if given), if any."""
    for table in _packaged_tables().values():
        if table.model_number == model_number and protocol in (None, table.protocol):
            return table
    return None
