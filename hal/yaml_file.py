"""Reading the project's YAML files (control tables, robot configs, calibrations).

:func:`load_mapping` reads one file whose top level is a mapping and turns every way that can
fail (unreadable, not YAML, not a mapping) into a one-line :class:`~hal.errors.ConfigError`
naming the file.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from hal.errors import ConfigError

__all__ = ["load_mapping"]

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
