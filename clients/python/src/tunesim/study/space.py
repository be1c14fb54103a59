"""The search space: designer parameters from the study file's [parameters] table, checked
against the parameter table (tunesim.parameters()) that validates tunings everywhere else.
A parameter without a range searches the table's whole range."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Optional

from .errors import StudyError

_SPEC_KEYS = {"low", "high", "log", "step", "values"}


@dataclass(frozen=True)
class Dimension:
    key: str                 # "suspension.damping_factor"
    low: float
    high: float
    log: bool = False
    step: Optional[float] = None
    values: Optional[tuple[float, ...]] = None   # the grid sampler's points (else 5 evenly spaced)
    unit: str = ""

    def grid(self) -> list[float]:
        if self.values is not None:
            return list(self.values)
        return [self.low + (self.high - self.low) * i / 4 for i in range(5)]


def _table() -> dict[str, dict[str, Any]]:
    from tunesim import parameters

    return {p["key"]: p for p in parameters()}


def _allowed(p: dict[str, Any]) -> str:
    unit = f" {p['unit']}" if p.get("unit") and p["unit"] != "1" else ""
    return f"{p['range']}{unit}"


def _number(key: str, field: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(float(value)):
        raise StudyError(f"parameters.{key}.{field} = {value!r} is not allowed: must be a finite number")
    return float(value)


def _inside(p: dict[str, Any], value: float) -> bool:
    if value < p["min"]:
        return False
    return value < p["max"] if p.get("max_exclusive") else value <= p["max"]


def _flatten(raw: dict[str, Any]) -> list[tuple[str, dict[str, Any]]]:
    """[parameters] as "section.name" = {spec} or as [parameters.section] name = {spec}."""
    out: list[tuple[str, dict[str, Any]]] = []
    for key, value in raw.items():
        if not isinstance(value, dict):
            raise StudyError(f"parameters.{key} = {value!r} is not allowed: must be a table "
                             "({ low = ..., high = ... } or {} for the parameter's whole range)")
        if "." in key or not value or set(value) & _SPEC_KEYS:
            out.append((key, value))
        else:
            for name, spec in value.items():
                if not isinstance(spec, dict):
                    raise StudyError(f"parameters.{key}.{name} = {spec!r} is not allowed: must be a table")
                out.append((f"{key}.{name}", spec))
    return out


def dimension(key: str, spec: dict[str, Any], table: dict[str, dict[str, Any]]) -> Dimension:
    if key not in table:
        raise StudyError(f"parameters: '{key}' is not a designer parameter; known: " + ", ".join(table))
    p = table[key]
    if p["kind"] != "scalar":
        raise StudyError(f"parameters: '{key}' is an array parameter; only scalar parameters can be searched")
    unknown = set(spec) - _SPEC_KEYS
    if unknown:
        raise StudyError(f"parameters.{key}: unknown field(s) {', '.join(sorted(unknown))}; allowed: "
                         + ", ".join(sorted(_SPEC_KEYS)))
    low = _number(key, "low", spec["low"]) if "low" in spec else float(p["min"])
    # An exclusive maximum ([0, 1)) is searched up to the largest double below it.
    high = _number(key, "high", spec["high"]) if "high" in spec else (
        math.nextafter(float(p["max"]), -math.inf) if p.get("max_exclusive") else float(p["max"]))
    for field, value in (("low", low), ("high", high)):
        if not _inside(p, value):
            raise StudyError(f"parameters.{key}.{field} = {value:g} is outside the parameter's allowed range {_allowed(p)}")
    if not low < high:
        raise StudyError(f"parameters.{key}: empty range [{low:g}, {high:g}]: low must be below high "
                         f"(allowed range {_allowed(p)})")
    log = bool(spec.get("log", False))
    if log and low <= 0:
        raise StudyError(f"parameters.{key}: log = true needs low > 0, got low = {low:g}")
    step = _number(key, "step", spec["step"]) if "step" in spec else None
    if step is not None and not 0 < step <= high - low:
        raise StudyError(f"parameters.{key}.step = {step:g} is not allowed: must be in (0, {high - low:g}]")
    if step is not None and log:
        raise StudyError(f"parameters.{key}: step and log = true cannot be combined")
    values = None
    if "values" in spec:
        if not isinstance(spec["values"], list) or not spec["values"]:
            raise StudyError(f"parameters.{key}.values must be a non-empty list of numbers")
        values = tuple(_number(key, "values", v) for v in spec["values"])
        for v in values:
            if not low <= v <= high:
                raise StudyError(f"parameters.{key}.values: {v:g} is outside [{low:g}, {high:g}]")
    return Dimension(key, low, high, log, step, values, p.get("unit", ""))


def search_space(raw: Any) -> list[Dimension]:
    if not isinstance(raw, dict) or not raw:
        raise StudyError("parameters: the study needs a [parameters] table with at least one designer parameter")
    table = _table()
    dims = [dimension(key, spec, table) for key, spec in _flatten(raw)]
    seen: set[str] = set()
    for d in dims:
        if d.key in seen:
            raise StudyError(f"parameters: '{d.key}' is given twice")
        seen.add(d.key)
    return dims
