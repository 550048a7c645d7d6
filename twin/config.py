"""Scenario configuration files: TOML, validated field by field with errors that name the field.

A scenario's configuration is a frozen dataclass whose fields carry their
TOML section, a help text and their bounds (see `setting`). `load` reads a
file into it, `dump` writes one back (every field, with its help as a
comment), so `twin config show SCENARIO > my.toml` gives a file to edit.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import tomllib
from pathlib import Path
from typing import Any, get_type_hints

from twin.errors import TwinError


def setting(default, section: str, help: str, minimum: float | None = None, maximum: float | None = None,
            choices: tuple | None = None, shape: tuple[int, ...] | None = None, row_sums: float | None = None):
    """A configuration field. shape: list (or list-of-lists) lengths; row_sums: each row must sum to this."""
    metadata = {"section": section, "help": help, "minimum": minimum, "maximum": maximum, "choices": choices,
                "shape": shape, "row_sums": row_sums}
    if isinstance(default, list):
        return dataclasses.field(default_factory=lambda: [list(r) if isinstance(r, list) else r for r in default],
                                 metadata=metadata)
    return dataclasses.field(default=default, metadata=metadata)


# Whole numbers reach the FMU as 32-bit integers: no field may hold more, whatever its own bounds.
INT_RANGE = (-(2**31), 2**31 - 1)


class ConfigError(TwinError):
    """A configuration file that cannot be used; the message names the field."""


def fields(cls) -> list[dataclasses.Field]:
    return [f for f in dataclasses.fields(cls) if "section" in f.metadata]


def _name(f: dataclasses.Field) -> str:
    return f"{f.metadata['section']}.{f.name}"


def _check_number(value, kind, where: str, f: dataclasses.Field):
    if kind is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{where} must be true or false, got {value!r}")
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"{where} must be a number, got {value!r}")
    if kind is int:
        if not isinstance(value, int):
            raise ConfigError(f"{where} must be a whole number, got {value!r}")
        if not INT_RANGE[0] <= value <= INT_RANGE[1]:
            raise ConfigError(f"{where} must fit a 32-bit integer, got {value}")
    else:
        value = float(value)
        if not math.isfinite(value):
            raise ConfigError(f"{where} must be finite, got {value!r}")
    low, high = f.metadata["minimum"], f.metadata["maximum"]
    if low is not None and value < low:
        raise ConfigError(f"{where} must be at least {low:g}, got {value:g}")
    if high is not None and value > high:
        raise ConfigError(f"{where} must be at most {high:g}, got {value:g}")
    return value


def _check(value, f: dataclasses.Field, kind, where: str):
    choices, shape = f.metadata["choices"], f.metadata["shape"]
    if choices is not None:
        if value not in choices:
            raise ConfigError(f"{where} must be one of {', '.join(map(repr, choices))}, got {value!r}")
        return value
    if kind is str:
        if not isinstance(value, str):
            raise ConfigError(f"{where} must be a string, got {value!r}")
        return value
    if shape is None:
        return _check_number(value, kind, where, f)
    item = int if "int" in str(kind) else float

    def walk(v, dims, at):
        if not isinstance(v, list) or len(v) != dims[0]:
            size = " x ".join(map(str, shape))
            raise ConfigError(f"{where} must be a list of {size} numbers" + (f" (row {at})" if at else "")
                              + f", got {v!r}")
        if len(dims) == 1:
            return [_check_number(x, item, f"{where}[{at}{i}]" if at else f"{where}[{i}]", f) for i, x in enumerate(v)]
        return [walk(x, dims[1:], f"{i}][") for i, x in enumerate(v)]

    value = walk(value, shape, "")
    if f.metadata["row_sums"] is not None:
        for i, row in enumerate(value if len(shape) == 2 else [value]):
            if abs(sum(row) - f.metadata["row_sums"]) > 1e-6:
                raise ConfigError(f"{where} row {i} must sum to {f.metadata['row_sums']:g}, sums to {sum(row):.6g}")
    return value


def from_mapping(cls, data: dict[str, Any], scenario: str, source: str = "config"):
    """Builds the dataclass from parsed TOML, or raises ConfigError naming the first bad field."""
    kinds = get_type_hints(cls)
    by_section: dict[str, dict[str, dataclasses.Field]] = {}
    for f in fields(cls):
        by_section.setdefault(f.metadata["section"], {})[f.name] = f
    named = data.get("scenario", scenario)
    if named != scenario:
        raise ConfigError(f"{source}: field 'scenario' is '{named}', this is a {scenario} configuration")
    values: dict[str, Any] = {}
    for section, entries in data.items():
        if section == "scenario":
            continue
        if section not in by_section or not isinstance(entries, dict):
            close = difflib.get_close_matches(section, by_section, n=1)
            hint = f" (did you mean [{close[0]}]?)" if close else f" (sections: {', '.join(sorted(by_section))})"
            raise ConfigError(f"{source}: unknown section [{section}]{hint}")
        for key, value in entries.items():
            f = by_section[section].get(key)
            if f is None:
                close = difflib.get_close_matches(key, by_section[section], n=1)
                hint = f" (did you mean '{section}.{close[0]}'?)" if close else ""
                raise ConfigError(f"{source}: unknown field '{section}.{key}'{hint}")
            values[key] = _check(value, f, kinds[key], f"{source}: field '{section}.{key}'")
    try:
        config = cls(**values)
    except ValueError as error:
        raise ConfigError(f"{source}: {error}") from None
    return config


def load(cls, path: str | Path, scenario: str):
    """Reads and validates a configuration file."""
    path = Path(path)
    return from_mapping(cls, _read(path), scenario, str(path))


def _read(path: Path) -> dict[str, Any]:
    """A configuration file's TOML, or a ConfigError saying in one line why it cannot be read."""
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConfigError(f"config file not found: {path}") from None
    except IsADirectoryError:
        raise ConfigError(f"{path} is a folder, not a config file") from None
    except PermissionError:
        raise ConfigError(f"{path} cannot be read (permission denied)") from None
    except UnicodeDecodeError:
        raise ConfigError(f"{path} is not a text file (not UTF-8)") from None
    except tomllib.TOMLDecodeError as error:
        raise ConfigError(f"{path}: not valid TOML: {error}") from None


def scenario_of(path: str | Path) -> str | None:
    """The `scenario` a configuration file names, if any."""
    named = _read(Path(path)).get("scenario")
    if named is not None and not isinstance(named, str):
        raise ConfigError(f"{path}: field 'scenario' must be a scenario's name, got {named!r}")
    return named


def replace(config, **changes):
    """A copy with some fields changed, each checked like a file's."""
    kinds = get_type_hints(type(config))
    by_name = {f.name: f for f in fields(type(config))}
    checked = {k: _check(v, by_name[k], kinds[k], f"field '{_name(by_name[k])}'") for k, v in changes.items()
               if v is not None}
    return dataclasses.replace(config, **checked)


def _toml(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, list):
        if value and isinstance(value[0], list):
            return "[\n" + "".join(f"    {_toml(row)},\n" for row in value) + "]"
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    return repr(value)


def dump(config, scenario: str, title: str) -> str:
    """The configuration as a commented TOML file."""
    lines = [f"# {title}", "# Copy, edit, run: twin run --config FILE", "", f'scenario = "{scenario}"']
    section = None
    for f in fields(type(config)):
        if f.metadata["section"] != section:
            section = f.metadata["section"]
            lines += ["", f"[{section}]"]
        lines.append(f"# {f.metadata['help']}")
        lines.append(f"{f.name} = {_toml(getattr(config, f.name))}")
    return "\n".join(lines) + "\n"
