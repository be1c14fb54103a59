"""Turns the tunings Python users write into what the C++ core takes: a designer TOML file (or
none: the built-in defaults) plus ``key=value`` assignments applied on top, exactly as the
daemon's SET_TUNING applies them (same parser, same validation, same error text)."""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any, Union

# Installed: the package's copy of data/; run from a source checkout: the repository's data/.
DATA_DIR = Path(__file__).resolve().parent / "data"
if not DATA_DIR.is_dir():
    DATA_DIR = Path(__file__).resolve().parents[4] / "data"

# A tuning: None (defaults), a TOML file path, a dict ({"suspension": {"damping_factor": 0.7}} or
# {"suspension.damping_factor": 0.7}), or "key=value" strings.
TuningLike = Union[None, str, "os.PathLike[str]", Mapping[str, Any], Iterable[str]]


def value_text(value: Any) -> str:
    """The text set_parameter parses: repr of a float is its shortest round-trip form, so the C++
    side reads back the same double; lists become comma-separated numbers."""
    if isinstance(value, bool):
        raise TypeError(f"a tuning value must be a number or a list of numbers, not {value!r}")
    if isinstance(value, (int, float)):
        return repr(float(value))
    if hasattr(value, "tolist"):  # numpy scalars and arrays
        return value_text(value.tolist())
    if isinstance(value, (list, tuple)):
        return ",".join(value_text(v) for v in value)
    return str(value)


def _flatten(mapping: Mapping[str, Any], out: list[tuple[str, str]]) -> None:
    for key, value in mapping.items():
        if isinstance(value, Mapping):  # a section table
            for name, v in value.items():
                out.append((f"{key}.{name}", value_text(v)))
        else:
            out.append((str(key), value_text(value)))


def kwarg_key(name: str) -> str:
    """suspension__damping_factor -> suspension.damping_factor (keyword arguments cannot hold dots)."""
    return name.replace("__", ".")


def split_tuning(tuning: TuningLike, overrides: Mapping[str, Any] | None = None) -> tuple[str, list[tuple[str, str]]]:
    """(file, assignments) for the C++ core. The file is '' for the defaults; overrides (designer
    keys, e.g. from keyword arguments) are applied after the tuning's own."""
    file = ""
    assignments: list[tuple[str, str]] = []
    if tuning is None:
        pass
    elif isinstance(tuning, (str, os.PathLike)):
        text = os.fspath(tuning)
        if "=" in text and not text.endswith(".toml"):
            _add_assignment(text, assignments)
        else:
            file = resolve_tuning_file(text)
    elif isinstance(tuning, Mapping):
        _flatten(tuning, assignments)
    else:
        for item in tuning:
            _add_assignment(str(item), assignments)
    if overrides:
        for key, value in overrides.items():
            assignments.append((kwarg_key(key), value_text(value)))
    return file, assignments


def _add_assignment(text: str, out: list[tuple[str, str]]) -> None:
    key, sep, value = text.partition("=")
    if not sep:
        raise ValueError(f"'{text}' is not a key=value assignment (e.g. suspension.damping_factor=0.7)")
    out.append((key.strip(), value.strip()))


def resolve_tuning_file(name_or_path: str) -> str:
    """A path as given, or a name of a shipped tuning ('soft' -> data/tunings/soft.toml)."""
    if os.sep in name_or_path or name_or_path.endswith(".toml"):
        return name_or_path
    shipped = DATA_DIR / "tunings" / f"{name_or_path}.toml"
    return str(shipped) if shipped.is_file() else name_or_path


def resolve_track(name_or_path: str | os.PathLike[str]) -> str:
    """A path as given, or a name of a shipped track ('gym' -> data/tracks/gym.toml)."""
    text = os.fspath(name_or_path)
    if os.sep in text or text.endswith(".toml"):
        return text
    return str(DATA_DIR / "tracks" / f"{text}.toml")


def manoeuvre_dir() -> str:
    return str(DATA_DIR / "manoeuvres")
