"""tunesim: the vehicle simulation in-process (Sim, evaluate, evaluate_many, evaluate_variants,
parameters) and the tools built on it. The C++ core is the project's own sim path, bound with nanobind."""

from __future__ import annotations

from typing import Any

from . import _core
from ._tuning import DATA_DIR
from .evaluate import evaluate, evaluate_many, evaluate_variants, metric_names
from .client import Client  # the daemon over LCM (pure Python)
from .sim import STATE_DTYPE, Sim, Snapshot

__all__ = ["Client", "DATA_DIR", "STATE_DTYPE", "Sim", "Snapshot", "evaluate", "evaluate_many", "evaluate_variants",
           "metric_names", "parameters", "parameter", "tuning_report", "tuning_toml"]


def parameters() -> list[dict[str, Any]]:
    """The designer parameter table, in tuning-file order: one dict per parameter with
    key ("suspension.damping_factor"), section, name, unit, kind ("scalar" / "array"), default,
    min, max, max_exclusive, range (text, e.g. "[0, 1)"), help, and for arrays min_count /
    max_count. The same table validates tunings in the daemon, tunesim-tune and tunesim-eval."""
    return _core.parameters()


def parameter(key: str) -> dict[str, Any]:
    """One entry of parameters() by key; KeyError names the known keys."""
    for p in _core.parameters():
        if p["key"] == key:
            return p
    raise KeyError(f"unknown tuning parameter '{key}'; known: " + ", ".join(p["key"] for p in _core.parameters()))


def tuning_report(tuning: Any = None, *, dt_s: float = 0.001, force: bool = False, **designer: Any) -> dict[str, Any]:
    """The solver's report of a tuning (derived, damper_clamps, stability, binding_limits, physics)
    without a simulation; ValueError names key, value and range."""
    import json

    from ._tuning import split_tuning

    file, assignments = split_tuning(tuning, designer)
    return json.loads(_core.tuning_report(file, assignments, float(dt_s), bool(force)))


def tuning_toml(tuning: Any = None, **designer: Any) -> str:
    """A tuning as a designer TOML document that tunesim-tune, tunesim-eval and the daemon accept."""
    from ._tuning import split_tuning

    file, assignments = split_tuning(tuning, designer)
    return _core.tuning_toml(file, assignments)
