"""The study file (TOML, clients/python/STUDY_FORMAT.md): read once, checked field by field, into
a Study. Every error names the file, the field, the value and what is allowed."""

from __future__ import annotations

import math
import os
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional

from .errors import StudyError
from .objectives import (Constraint, Objective, flatten_report, manoeuvre_metrics, manoeuvre_name,
                         parse_constraints, parse_objectives)
from .space import Dimension, search_space

SAMPLERS = ("tpe", "nsga2", "cmaes", "random", "grid")
_FIELDS = {"name", "description", "manoeuvres", "baseline", "trials", "seed", "batch", "sampler",
           "parameters", "objectives", "constraints"}
MAX_TRIALS = 100000


@dataclass(frozen=True)
class Study:
    name: str
    description: str
    manoeuvres: list[str]               # what evaluate() takes: shipped names or paths
    baseline: Optional[str]             # the tuning searched around (a file or shipped name), None = defaults
    trials: int
    seed: int
    batch: int
    sampler: str
    dimensions: list[Dimension]
    objectives: list[Objective]
    constraints: list[Constraint] = field(default_factory=list)
    source: str = ""

    @property
    def manoeuvre_names(self) -> list[str]:
        return [manoeuvre_name(m) for m in self.manoeuvres]


def _int(name: str, raw: dict[str, Any], default: Optional[int], low: int, high: int) -> int:
    value = raw.get(name, default)
    if value is None:
        raise StudyError(f"{name} is required: an integer in [{low}, {high}]")
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
        raise StudyError(f"{name} = {value!r} is not allowed: must be an integer in [{low}, {high}]")
    return value


def _resolve(base: Path, text: str) -> str:
    """A relative path in a study file is relative to the file; a bare name is a shipped file."""
    if os.sep in text or text.endswith(".toml"):
        p = Path(text)
        return str(p if p.is_absolute() else (base / p).resolve())
    return text


def parse(raw: dict[str, Any], base: Path = Path("."), source: str = "") -> Study:
    from tunesim import tuning_report

    unknown = set(raw) - _FIELDS
    if unknown:
        raise StudyError(f"unknown field(s) {', '.join(sorted(unknown))}; allowed: {', '.join(sorted(_FIELDS))}")
    manoeuvres = raw.get("manoeuvres")
    if not isinstance(manoeuvres, list) or not manoeuvres or not all(isinstance(m, str) and m for m in manoeuvres):
        raise StudyError(f"manoeuvres = {manoeuvres!r} is not allowed: must be a non-empty list of manoeuvre "
                         "names (settle, bump, ...) or files")
    manoeuvres = [_resolve(base, m) for m in manoeuvres]
    names = [manoeuvre_name(m) for m in manoeuvres]
    if len(set(names)) != len(names):
        raise StudyError(f"manoeuvres: {names} names one manoeuvre twice")
    known = {name: manoeuvre_metrics(m) for name, m in zip(names, manoeuvres)}
    baseline = raw.get("baseline")
    if baseline is not None and not isinstance(baseline, str):
        raise StudyError(f"baseline = {baseline!r} is not allowed: must be a tuning file or a shipped tuning name")
    baseline = _resolve(base, baseline) if baseline else None
    try:
        report = tuning_report(baseline)
    except ValueError as e:
        raise StudyError(f"baseline: {e}") from None
    report_keys = set(flatten_report(report))
    sampler = raw.get("sampler", "tpe")
    if sampler not in SAMPLERS:
        raise StudyError(f"sampler = {sampler!r} is not allowed: must be one of {', '.join(SAMPLERS)}")
    dims = search_space(raw.get("parameters"))
    objectives = parse_objectives(raw.get("objectives"), known, report_keys)
    if sampler == "cmaes" and len(objectives) > 1:
        raise StudyError("sampler = 'cmaes' searches one objective; use nsga2 or tpe for a Pareto front")
    constraints = parse_constraints(raw.get("constraints"), known, report_keys)
    if sampler == "cmaes" and constraints:
        raise StudyError("sampler = 'cmaes' does not take constraints; use tpe, nsga2 or random")
    name = raw.get("name", Path(source).stem if source else "study")
    if not isinstance(name, str) or not name:
        raise StudyError(f"name = {name!r} is not allowed: must be a non-empty string")
    trials = _int("trials", raw, None, 1, MAX_TRIALS)
    if sampler == "grid":
        points = math.prod(len(d.grid()) for d in dims)
        trials = min(trials, points)
    return Study(name=name, description=str(raw.get("description", "")), manoeuvres=manoeuvres, baseline=baseline,
                 trials=trials, seed=_int("seed", raw, 0, 0, 2**32 - 1), batch=_int("batch", raw, 4, 1, 1024),
                 sampler=sampler, dimensions=dims, objectives=objectives, constraints=constraints, source=source)


def load(path: str | os.PathLike[str]) -> Study:
    p = Path(path)
    try:
        with open(p, "rb") as f:
            raw = tomllib.load(f)
    except FileNotFoundError:
        raise StudyError(f"{p}: no such study file") from None
    except tomllib.TOMLDecodeError as e:
        raise StudyError(f"{p}: {e}") from None
    try:
        return parse(raw, p.resolve().parent, str(p))
    except StudyError as e:
        raise StudyError(f"{p}: {e}") from None
