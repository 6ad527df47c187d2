"""Dynamixel control tables, loaded from the YAML files in ``firmware_config/control_tables``.

A :class:`ControlTable` is the model's register map (Protocol 1.0): name, address, size in bytes,
access, EEPROM or RAM, power-on value, valid write range and unit of every register, plus the
servo's physical figures (stall torque, no-load speed). Both the client drivers and the virtual
servos read the same table, so an address lives in exactly one place.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from itertools import pairwise
from pathlib import Path
from typing import Any, Literal

from firmware_config import CONTROL_TABLES_DIR
from hal.errors import ConfigError
from hal.yaml_file import load_mapping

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
    valid_range: tuple[int, int] | None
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


_REGISTER_FIELDS: dict[str, tuple[type, ...]] = {
    "name": (str,),
    "address": (int,),
    "size": (int,),
    "access": (str,),
    "area": (str,),
    "initial": (int, type(None)),
    "range": (list, type(None)),
    "unit": (str,),
}
_PHYSICAL_FIELDS = (
    "stall_torque_nm",
    "no_load_speed_rpm",
    "gear_ratio",
    "mass_kg",
    "ticks_per_revolution",
    "speed_unit_rpm",
)


def _type_name(types: tuple[type, ...]) -> str:
    return " or ".join("null" if t is type(None) else t.__name__ for t in types)


def _require(
    mapping: dict[str, Any], key: str, types: tuple[type, ...], path: str, where: str
) -> Any:
    if key not in mapping:
        raise ConfigError(path, f"{where}{key}", f"missing (expected {_type_name(types)})")
    value = mapping[key]
    is_bool = isinstance(value, bool)
    if is_bool or not isinstance(value, types):
        # bool is a subclass of int; a register value is never a boolean
        raise ConfigError(
            path, f"{where}{key}", f"expected {_type_name(types)}, got {value!r}"
        )
    return value


def _parse_register(raw: Any, path: str, index: int) -> Register:
    where = f"registers[{index}]."
    if not isinstance(raw, dict):
        raise ConfigError(path, f"registers[{index}]", f"expected a mapping, got {raw!r}")
    fields = {
        key: _require(raw, key, types, path, where) for key, types in _REGISTER_FIELDS.items()
    }
    if fields["access"] not in ("R", "RW"):
        raise ConfigError(path, f"{where}access", f"expected R or RW, got {fields['access']!r}")
    if fields["area"] not in ("eeprom", "ram"):
        raise ConfigError(path, f"{where}area", f"expected eeprom or ram, got {fields['area']!r}")
    if fields["size"] not in (1, 2, 4):
        raise ConfigError(path, f"{where}size", f"expected 1, 2 or 4 bytes, got {fields['size']}")
    if fields["address"] < 0:
        raise ConfigError(path, f"{where}address", f"must be >= 0, got {fields['address']}")
    valid_range: tuple[int, int] | None = None
    if fields["range"] is not None:
        bounds = fields["range"]
        if (
            len(bounds) != 2
            or not all(isinstance(b, int) and not isinstance(b, bool) for b in bounds)
            or bounds[0] > bounds[1]
        ):
            raise ConfigError(path, f"{where}range", f"expected [min, max] integers, got {bounds}")
        valid_range = (bounds[0], bounds[1])
    if fields["access"] == "RW" and valid_range is None:
        raise ConfigError(path, f"{where}range", "a writable register needs a [min, max] range")
    signed = raw.get("signed", False)
    if not isinstance(signed, bool):
        raise ConfigError(path, f"{where}signed", f"expected true or false, got {signed!r}")
    description = raw.get("description", "")
    if not isinstance(description, str):
        raise ConfigError(path, f"{where}description", f"expected a string, got {description!r}")
    return Register(
        name=fields["name"],
        address=fields["address"],
        size=fields["size"],
        access=fields["access"],
        area=fields["area"],
        initial=fields["initial"],
        valid_range=valid_range,
        unit=fields["unit"],
        signed=signed,
        description=description,
    )


def load_control_table(path: str | Path) -> ControlTable:
    """Load and validate one control-table YAML file.

    Raises :class:`ConfigError` naming the file and the field for a missing field, a value of the
    wrong type, a duplicate name, or two registers whose address ranges overlap.
    """
    path_text = str(path)
    document = load_mapping(path)
    model = _require(document, "model", (str,), path_text, "")
    model_number = _require(document, "model_number", (int,), path_text, "")
    protocol = float(_require(document, "protocol", (int, float), path_text, ""))
    physical_raw = _require(document, "physical", (dict,), path_text, "")
    physical_values = {
        key: float(_require(physical_raw, key, (int, float), path_text, "physical."))
        for key in _PHYSICAL_FIELDS
    }
    physical = ServoPhysics(
        stall_torque_nm=physical_values["stall_torque_nm"],
        no_load_speed_rpm=physical_values["no_load_speed_rpm"],
        gear_ratio=physical_values["gear_ratio"],
        mass_kg=physical_values["mass_kg"],
        ticks_per_revolution=int(physical_values["ticks_per_revolution"]),
        speed_unit_rpm=physical_values["speed_unit_rpm"],
    )
    raw_registers = _require(document, "registers", (list,), path_text, "")
    registers = [_parse_register(raw, path_text, i) for i, raw in enumerate(raw_registers)]
    seen: dict[str, int] = {}
    for index, register in enumerate(registers):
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
        model=model,
        model_number=model_number,
        protocol=protocol,
        physical=physical,
        registers=tuple(registers),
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


def control_table_for_model_number(model_number: int) -> ControlTable | None:
    """The packaged control table whose Model Number is ``model_number``, if any."""
    for table in _packaged_tables().values():
        if table.model_number == model_number:
            return table
    return None
