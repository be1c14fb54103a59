"""Objectives and constraints: expressions over the metrics of one trial.

A metric reference is ``MANOEUVRE.METRIC`` (a metric the manoeuvre's file reports, e.g.
``bump.max_compression_fraction``) or ``stability.PATH`` / ``derived.PATH`` (a number of the
tuning solver's report, e.g. ``stability.effective.normal.min_rk4_margin``), optionally wrapped
in ``abs(...)``. A constraint is ``REF <= NUMBER`` or ``REF >= NUMBER``; Optuna takes it as
``value - bound <= 0`` (or ``bound - value``), so 0 or below is feasible. An undefined (NaN)
metric breaks its constraint."""

from __future__ import annotations

import math
import re
import tomllib
from dataclasses import dataclass
from typing import Any, Mapping

from .errors import StudyError

_REF = r"[A-Za-z_][A-Za-z0-9_]*(?:\.[A-Za-z0-9_]+)+"
_EXPR = re.compile(rf"^\s*(?:abs\(\s*(?P<absref>{_REF})\s*\)|(?P<ref>{_REF}))\s*$")
_CONSTRAINT = re.compile(r"^(?P<lhs>.+?)\s*(?P<op><=|>=)\s*(?P<bound>[-+0-9.eE]+)\s*$")
INFEASIBLE = 1.0e12  # the constraint value of an undefined metric (Optuna refuses NaN)
REPORT_SECTIONS = ("stability", "derived")


@dataclass(frozen=True)
class MetricExpr:
    ref: str          # "bump.max_compression_fraction"
    absolute: bool

    @property
    def text(self) -> str:
        return f"abs({self.ref})" if self.absolute else self.ref

    def value(self, metrics: Mapping[str, float]) -> float:
        v = float(metrics.get(self.ref, math.nan))
        return abs(v) if self.absolute else v


@dataclass(frozen=True)
class Objective:
    expr: MetricExpr
    direction: str    # "minimize" or "maximize"


@dataclass(frozen=True)
class Constraint:
    expr: MetricExpr
    op: str           # "<=" or ">="
    bound: float

    @property
    def text(self) -> str:
        return f"{self.expr.text} {self.op} {self.bound:g}"

    def violation(self, metrics: Mapping[str, float]) -> float:
        v = self.expr.value(metrics)
        if not math.isfinite(v):
            return INFEASIBLE
        return v - self.bound if self.op == "<=" else self.bound - v


def manoeuvre_metrics(manoeuvre: str) -> list[str]:
    """The metrics a manoeuvre's file reports (its `metrics` list)."""
    from tunesim._tuning import manoeuvre_dir

    path = manoeuvre if manoeuvre.endswith(".toml") else f"{manoeuvre_dir()}/{manoeuvre}.toml"
    try:
        with open(path, "rb") as f:
            return list(tomllib.load(f).get("metrics", []))
    except FileNotFoundError:
        raise StudyError(f"manoeuvres: '{manoeuvre}' is not a shipped manoeuvre or a file ({path} not found)") from None
    except tomllib.TOMLDecodeError as e:
        raise StudyError(f"manoeuvres: {path}: {e}") from None


def manoeuvre_name(manoeuvre: str) -> str:
    """The prefix metric references use: the file's stem ('data/x/bump.toml' -> 'bump')."""
    return manoeuvre.rsplit("/", 1)[-1].removesuffix(".toml")


def flatten_report(report: Mapping[str, Any]) -> dict[str, float]:
    """Numbers (and booleans as 0 / 1) of the tuning report's stability and derived sections by
    dotted path; lists are left out."""
    out: dict[str, float] = {}

    def walk(prefix: str, node: Any) -> None:
        if isinstance(node, Mapping):
            for k, v in node.items():
                walk(f"{prefix}.{k}", v)
        elif isinstance(node, bool):
            out[prefix] = 1.0 if node else 0.0
        elif isinstance(node, (int, float)):
            out[prefix] = float(node)

    for section in REPORT_SECTIONS:
        walk(section, report.get(section, {}))
    return out


def parse_expr(field: str, text: Any, known: Mapping[str, list[str]], report_keys: set[str]) -> MetricExpr:
    """known: manoeuvre name -> its metrics; report_keys: flatten_report's keys."""
    if not isinstance(text, str) or not (m := _EXPR.match(text)):
        raise StudyError(f"{field} = {text!r} is not a metric reference: write MANOEUVRE.METRIC "
                         "(e.g. bump.max_compression_fraction) or stability.PATH, optionally in abs(...)")
    ref = m["absref"] or m["ref"]
    head, _, metric = ref.partition(".")
    if head in REPORT_SECTIONS:
        if ref not in report_keys:
            near = sorted(k for k in report_keys if k.startswith(head + "."))
            raise StudyError(f"{field}: unknown metric '{ref}'; the tuning report has: " + ", ".join(near))
    elif head not in known:
        raise StudyError(f"{field}: unknown metric '{ref}': '{head}' is not one of the study's manoeuvres "
                         f"({', '.join(known)}) or {' / '.join(REPORT_SECTIONS)}")
    elif metric not in known[head]:
        raise StudyError(f"{field}: unknown metric '{ref}'; manoeuvre {head} reports: " + ", ".join(known[head]))
    return MetricExpr(ref, m["absref"] is not None)


def parse_objectives(raw: Any, known: Mapping[str, list[str]], report_keys: set[str]) -> list[Objective]:
    if not isinstance(raw, list) or not raw:
        raise StudyError("objectives: the study needs at least one [[objectives]] entry "
                         "(metric = \"bump.max_compression_fraction\", direction = \"minimize\")")
    out = []
    for i, entry in enumerate(raw):
        field = f"objectives[{i}]"
        if not isinstance(entry, dict):
            raise StudyError(f"{field} must be a table with metric and direction")
        direction = entry.get("direction", "minimize")
        if direction not in ("minimize", "maximize"):
            raise StudyError(f"{field}.direction = {direction!r} is not allowed: must be 'minimize' or 'maximize'")
        out.append(Objective(parse_expr(f"{field}.metric", entry.get("metric"), known, report_keys), direction))
    return out


def parse_constraints(raw: Any, known: Mapping[str, list[str]], report_keys: set[str]) -> list[Constraint]:
    if raw is None:
        return []
    if not isinstance(raw, list):
        raise StudyError("constraints must be a list of strings such as \"bump.max_compression_fraction <= 0.9\"")
    out = []
    for i, text in enumerate(raw):
        field = f"constraints[{i}]"
        m = _CONSTRAINT.match(text) if isinstance(text, str) else None
        if not m:
            raise StudyError(f"{field} = {text!r} is not a constraint: write METRIC <= NUMBER or METRIC >= NUMBER")
        try:
            bound = float(m["bound"])
        except ValueError:
            raise StudyError(f"{field}: bound {m['bound']!r} is not a number") from None
        if not math.isfinite(bound):
            raise StudyError(f"{field}: bound {m['bound']!r} must be finite")
        out.append(Constraint(parse_expr(field, m["lhs"], known, report_keys), m["op"], bound))
    return out
