"""The project's YAML files (control tables, robot configs, calibrations) as typed documents.

:func:`load_mapping` reads one file whose top level is a mapping and turns every way that can fail
(unreadable, not YAML, not a mapping) into a one-line :class:`~hal.errors.ConfigError` naming the
file. A frozen dataclass says what a file holds, and :func:`load_document` checks it.

Every config file of the project (control tables, robot configs, calibrations) is read this way,
so each one rejects the same mistakes with the same kind of message, a
:class:`~hal.errors.ConfigError` naming the file and the field's path (``joints[1].servo_id``):

- a missing field (one without a default): ``missing (expected int)``;
- a value of the wrong type: ``expected int, got 'twelve'`` (a boolean is never a number; an
  int is accepted where a float is expected);
- an unknown key: ``unknown key; known: ...`` (a typo is an error, not a silent default);
- a wrong length of a fixed-size list (``tuple[float, float]``), a value outside a ``Literal``.

Supported field types: ``str``, ``int``, ``float``, ``bool``, ``X | None``, ``Literal[...]``,
``list[X]``, ``tuple[X, X]`` / ``tuple[X, ...]``, ``dict[str, X]``, ``Any`` and nested
dataclasses. A field's metadata key ``yaml`` gives its key in the file when it differs from the
attribute name (``field(metadata={"yaml": "limits_deg"})``). Checks of values (ranges, cross
references) stay with the code that knows what the values mean.
"""

from __future__ import annotations

import dataclasses
import types
import typing
from functools import cache
from pathlib import Path
from typing import Any, TypeVar

import yaml

from hal.errors import ConfigError

__all__ = ["load_document", "load_mapping", "parse_document"]

T = TypeVar("T")

_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
"""libyaml's safe loader where PyYAML was built with it (about ten times faster), else PyYAML's."""


def _describe_yaml_error(error: Exception) -> str:
    """A one-line description of a ``yaml.YAMLError``: what was wrong and where (line, column)."""
    problem = getattr(error, "problem", None) or str(error).splitlines()[0]
    mark = getattr(error, "problem_mark", None)
    where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
    context = getattr(error, "context", None)
    return f"not valid YAML{where}: {problem}" + (f" ({context})" if context else "")


def load_mapping(path: str | Path) -> dict[str, Any]:
    """The top-level mapping of the YAML file at ``path``."""
    text = str(path)
    try:
        document = yaml.load(Path(path).read_text(encoding="utf-8"), Loader=_LOADER)
    except OSError as error:
        raise ConfigError(text, "(file)", f"cannot read: {error.strerror}") from error
    except yaml.YAMLError as error:
        raise ConfigError(text, "(file)", _describe_yaml_error(error)) from error
    if not isinstance(document, dict):
        raise ConfigError(text, "(top level)", "expected a mapping")
    return document


def load_document(cls: type[T], path: str | Path) -> T:
    """Read the YAML file at ``path`` as a ``cls`` (a dataclass)."""
    return parse_document(cls, load_mapping(path), str(path))


def parse_document(cls: type[T], value: Any, path: str, where: str = "") -> T:
    """``value`` (parsed YAML) as a ``cls``; ``path`` and ``where`` locate it for errors."""
    return typing.cast(T, _convert(cls, value, path, where))


@cache
def _hints(cls: type) -> dict[str, Any]:
    return typing.get_type_hints(cls)


def _describe(kind: Any) -> str:
    origin = typing.get_origin(kind)
    if kind is type(None):
        return "null"
    if origin in (typing.Union, types.UnionType):
        return " or ".join(_describe(k) for k in typing.get_args(kind))
    if origin is typing.Literal:
        return " or ".join(str(v) for v in typing.get_args(kind))
    if origin in (list, tuple):
        return "a list"
    if origin is dict or dataclasses.is_dataclass(kind):
        return "a mapping"
    return getattr(kind, "__name__", str(kind))


def _fail(path: str, where: str, problem: str) -> ConfigError:
    return ConfigError(path, where or "(top level)", problem)


def _convert(kind: Any, value: Any, path: str, where: str) -> Any:
    origin = typing.get_origin(kind)
    if kind is Any:
        return value
    if dataclasses.is_dataclass(kind) and isinstance(kind, type):
        return _dataclass(kind, value, path, where)
    if origin in (typing.Union, types.UnionType):
        options = typing.get_args(kind)
        if value is None and type(None) in options:
            return None
        present = [option for option in options if option is not type(None)]
        if len(present) == 1:  # X | None: the value is an X, and X's own errors say what is wrong
            return _convert(present[0], value, path, where)
        for option in options:
            if option is not type(None):
                try:
                    return _convert(option, value, path, where)
                except ConfigError:
                    continue
        raise _fail(path, where, f"expected {_describe(kind)}, got {value!r}")
    if origin is typing.Literal:
        if value not in typing.get_args(kind):
            raise _fail(path, where, f"expected {_describe(kind)}, got {value!r}")
        return value
    if origin is list:
        (item,) = typing.get_args(kind)
        items = _sequence(value, path, where)
        return [_convert(item, v, path, f"{where}[{i}]") for i, v in enumerate(items)]
    if origin is tuple:
        return _tuple(kind, value, path, where)
    if origin is dict:
        _, item = typing.get_args(kind)
        if not isinstance(value, dict):
            raise _fail(path, where, f"expected a mapping, got {value!r}")
        return {
            str(k): _convert(item, v, path, f"{where}.{k}" if where else str(k))
            for k, v in value.items()
        }
    return _scalar(kind, value, path, where)


def _scalar(kind: Any, value: Any, path: str, where: str) -> Any:
    if kind is bool:
        if not isinstance(value, bool):
            raise _fail(path, where, f"expected true or false, got {value!r}")
        return value
    if isinstance(value, bool):  # bool is a subclass of int; a number is never a boolean
        raise _fail(path, where, f"expected {_describe(kind)}, got {value!r}")
    if kind is float and isinstance(value, int | float):
        return float(value)
    if kind in (int, str) and isinstance(value, kind):
        return value
    raise _fail(path, where, f"expected {_describe(kind)}, got {value!r}")


def _sequence(value: Any, path: str, where: str) -> list[Any]:
    if not isinstance(value, list):
        raise _fail(path, where, f"expected a list, got {value!r}")
    return value


def _tuple(kind: Any, value: Any, path: str, where: str) -> tuple[Any, ...]:
    args = typing.get_args(kind)
    items = _sequence(value, path, where)
    if len(args) == 2 and args[1] is Ellipsis:
        return tuple(_convert(args[0], v, path, f"{where}[{i}]") for i, v in enumerate(items))
    if len(items) != len(args):
        raise _fail(path, where, f"expected a list of {len(args)}, got {value!r}")
    pairs = enumerate(zip(args, items, strict=True))
    return tuple(_convert(a, v, path, f"{where}[{i}]") for i, (a, v) in pairs)


def _dataclass(cls: type, value: Any, path: str, where: str) -> Any:
    if not isinstance(value, dict):
        raise _fail(path, where, f"expected a mapping, got {value!r}")
    hints = _hints(cls)
    prefix = f"{where}." if where else ""
    fields = {f.metadata.get("yaml", f.name): f for f in dataclasses.fields(cls) if f.init}
    for key in value:
        if key not in fields:
            raise _fail(path, f"{prefix}{key}", f"unknown key; known: {', '.join(fields)}")
    arguments: dict[str, Any] = {}
    for key, spec in fields.items():
        if key not in value:
            no_default = dataclasses.MISSING
            if spec.default is no_default and spec.default_factory is no_default:
                expected = _describe(hints[spec.name])
                raise _fail(path, f"{prefix}{key}", f"missing (expected {expected})")
            continue
        arguments[spec.name] = _convert(hints[spec.name], value[key], path, f"{prefix}{key}")
    return cls(**arguments)
