"""Manoeuvre evaluations in-process: the runner and metrics of tunesim-eval (sim_server/study),
called the same way, so the metrics are bit-identical to ``tunesim-eval --json``. The GIL is
released while the manoeuvres run."""

from __future__ import annotations

import math
import os
from collections.abc import Iterable, Mapping, Sequence
from typing import Any, Optional, Union

from . import _core
from ._tuning import TuningLike, manoeuvre_dir, split_tuning

ManoeuvreLike = Union[str, "os.PathLike[str]"]


def _job(manoeuvre: ManoeuvreLike, tuning: TuningLike, overrides: Optional[Mapping[str, Any]], dt_s: float,
         force: bool) -> tuple[str, str, list[tuple[str, str]], float, bool]:
    file, assignments = split_tuning(tuning, overrides)
    return (os.fspath(manoeuvre), file, assignments, float(dt_s), bool(force))


def _rate(telemetry_rate_hz: Optional[float]) -> float:
    if telemetry_rate_hz is None:
        return 0.0
    rate = float(telemetry_rate_hz)
    if not (math.isfinite(rate) and 0.1 <= rate <= 100000.0):
        raise ValueError(f"telemetry_rate_hz = {telemetry_rate_hz!r} is not allowed: must be in [0.1, 100000] Hz")
    return rate


def evaluate(manoeuvre: ManoeuvreLike, tuning: TuningLike = None, telemetry_rate_hz: Optional[float] = None, *,
             dt_s: float = 0.001, force: bool = False, **designer: Any) -> dict[str, Any]:
    """Runs a manoeuvre (a shipped name: settle, bump, banked_hairpin, launch, braking,
    step_steer, lap; or a path) for one tuning and returns
    ``{"manoeuvre": name, "metrics": {name: float (NaN where undefined)}, "simulated_s": float}``
    plus ``"telemetry"`` (NumPy arrays per column, wheels as N x 4) when telemetry_rate_hz is given.
    Designer keys as keyword arguments override the tuning (``suspension__damping_factor=0.7``).
    Raises ValueError naming the manoeuvre or tuning key, value and range."""
    result = _core.evaluate_batch([_job(manoeuvre, tuning, designer, dt_s, force)], manoeuvre_dir(),
                                  _rate(telemetry_rate_hz), 1)[0]
    if "error" in result:
        raise ValueError(result["error"])
    return result


def evaluate_many(pairs: Iterable[Union[tuple[ManoeuvreLike, TuningLike], Sequence[Any]]],
                  telemetry_rate_hz: Optional[float] = None, *, dt_s: float = 0.001, force: bool = False,
                  threads: int = 1, errors: str = "raise") -> list[dict[str, Any]]:
    """Evaluates several (manoeuvre, tuning) pairs in one call with the GIL released; results in
    the pairs' order, each as evaluate() returns it. threads > 1 runs them on that many threads
    (the results do not depend on it). errors="raise" raises ValueError at the first failed pair
    (naming its index); errors="return" puts ``{"error": message}`` in its place instead."""
    if errors not in ("raise", "return"):
        raise ValueError(f"errors = {errors!r} is not allowed: must be 'raise' or 'return'")
    if threads < 1:
        raise ValueError(f"threads = {threads} is not allowed: must be >= 1")
    jobs = []
    for pair in pairs:
        manoeuvre, tuning = pair[0], pair[1] if len(pair) > 1 else None
        jobs.append(_job(manoeuvre, tuning, None, dt_s, force))
    results = _core.evaluate_batch(jobs, manoeuvre_dir(), _rate(telemetry_rate_hz), int(threads))
    if errors == "raise":
        for i, r in enumerate(results):
            if "error" in r:
                raise ValueError(f"pair {i}: {r['error']}")
    return results


def evaluate_variants(manoeuvres: Sequence[ManoeuvreLike], variants: Iterable[Optional[Mapping[str, Any]]],
                      baseline: TuningLike = None, telemetry_rate_hz: Optional[float] = None, *, dt_s: float = 0.001,
                      force: bool = False, threads: int = 1, errors: str = "raise") -> list[list[dict[str, Any]]]:
    """Evaluates every manoeuvre for every variant of one baseline tuning, in one call with the
    GIL released. A variant is a dict of designer keys (``{"suspension.damping_factor": 0.7}``, or
    ``suspension__damping_factor``; None or {} is the baseline itself) applied on top of the
    baseline, as keyword arguments are in evaluate(). The baseline (None, a file, a shipped name, a
    dict or "key=value" strings, as everywhere) is resolved once for all variants. Returns
    ``results[i][j]``, variant i on manoeuvre j, each as evaluate() returns it; bit-identical to
    ``evaluate(manoeuvres[j], baseline, **variants[i])`` and independent of threads.
    errors="raise" raises ValueError at the first failure (naming the variant and the manoeuvre);
    errors="return" puts ``{"error": message}`` in its place instead."""
    if errors not in ("raise", "return"):
        raise ValueError(f"errors = {errors!r} is not allowed: must be 'raise' or 'return'")
    if threads < 1:
        raise ValueError(f"threads = {threads} is not allowed: must be >= 1")
    names = [os.fspath(m) for m in manoeuvres]
    file, base = split_tuning(baseline)
    rows = []
    for variant in variants:
        _, extra = split_tuning(None, variant)
        rows.append(base + extra)
    jobs = [(m, file, assignments, float(dt_s), bool(force)) for assignments in rows for m in names]
    flat = _core.evaluate_batch(jobs, manoeuvre_dir(), _rate(telemetry_rate_hz), int(threads)) if jobs else []
    results = [flat[i * len(names):(i + 1) * len(names)] for i in range(len(rows))]
    if errors == "raise":
        for i, row in enumerate(results):
            for m, r in zip(names, row):
                if "error" in r:
                    raise ValueError(f"variant {i}, manoeuvre {m}: {r['error']}")
    return results


def metric_names() -> dict[str, str]:
    """Every metric a manoeuvre file may ask for, with what it measures."""
    return dict(_core.metric_names())
