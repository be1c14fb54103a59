"""The study's table outputs: trials.csv (parameters, objectives, metrics, worker, seconds) and
best.toml (the best feasible tuning as a designer file that tunesim-tune, the daemon's --tuning
and `tunesim tune set --file` accept). Best: among complete trials that satisfy every constraint,
the Pareto front of the objectives; of those, the one best on the first objective (ties: the
lowest trial number)."""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Any, Optional

from .objectives import REPORT_SECTIONS
from .spec import Study


def info(trial: Any) -> dict[str, Any]:
    """What a trial recorded: its result (metrics, worker, seconds, cpu_s, simulated_s, attempts)
    and fail_reason."""
    d = dict(trial.user_attrs.get("result", {}))
    d.update({k: v for k, v in trial.user_attrs.items() if k != "result"})
    d.setdefault("metrics", {})
    return d


def violations(trial: Any) -> list[float]:
    return list(trial.system_attrs.get("constraints", []))


def complete(study: Any) -> list[Any]:
    import optuna

    return sorted(study.get_trials(deepcopy=False, states=[optuna.trial.TrialState.COMPLETE]), key=lambda t: t.number)


def feasible(spec: Study, trial: Any) -> bool:
    return all(v <= 0 for v in violations(trial)) if spec.constraints else True


def _key(spec: Study, values: list[float]) -> list[float]:
    """Objective values turned so that smaller is better."""
    return [v if o.direction == "minimize" else -v for o, v in zip(spec.objectives, values)]


def pareto_front(spec: Study, trials: list[Any]) -> list[Any]:
    keyed = [(_key(spec, t.values), t) for t in trials]

    def dominated(a: list[float]) -> bool:
        return any(all(x <= y for x, y in zip(b, a)) and any(x < y for x, y in zip(b, a)) for b, _ in keyed)

    return [t for k, t in keyed if not dominated(k)]


def best_trial(spec: Study, study: Any) -> Optional[Any]:
    ok = [t for t in complete(study) if feasible(spec, t)]
    if not ok:
        return None
    front = pareto_front(spec, ok)
    return min(front, key=lambda t: (_key(spec, t.values)[0], t.number))


def metric_columns(spec: Study, trials: list[Any]) -> list[str]:
    """Every manoeuvre metric, plus the tuning-report numbers the objectives or constraints use."""
    used = {o.expr.ref for o in spec.objectives} | {c.expr.ref for c in spec.constraints}
    names: set[str] = set()
    for t in trials:
        for k in info(t)["metrics"]:
            if k.split(".", 1)[0] not in REPORT_SECTIONS or k in used:
                names.add(k)
    return sorted(names)


def _cell(v: Any) -> Any:
    if isinstance(v, float) and math.isnan(v):
        return "nan"
    return "" if v is None else v


def write_trials_csv(spec: Study, study: Any, path: Path) -> None:
    trials = sorted(study.get_trials(deepcopy=False), key=lambda t: t.number)
    params = [d.key for d in spec.dimensions]
    metrics = metric_columns(spec, trials)
    objectives = [f"objective {o.expr.text}" for o in spec.objectives]
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["number", "state", *params, *objectives, "feasible", *metrics, "worker", "seconds",
                    "cpu_s", "simulated_s", "attempts", "fail_reason"])
        for t in trials:
            i = info(t)
            m = i["metrics"]
            values = list(t.values) if t.values is not None else [""] * len(objectives)
            w.writerow([t.number, t.state.name, *[_cell(t.params.get(k)) for k in params], *map(_cell, values),
                        feasible(spec, t) if t.values is not None else "",
                        *[_cell(m.get(k)) for k in metrics], i.get("worker", ""),
                        _cell(i.get("seconds")), _cell(i.get("cpu_s")), _cell(i.get("simulated_s")),
                        _cell(i.get("attempts")), i.get("fail_reason", "")])


def best_toml(spec: Study, trial: Any) -> str:
    from tunesim import tuning_toml

    from .trial import _kwargs

    header = [f"# Best tuning of study '{spec.name}' (trial {trial.number}), from "
              f"{spec.baseline or 'the built-in defaults'} with:"]
    header += [f"#   {k} = {v!r}" for k, v in trial.params.items()]
    header += [f"# {o.expr.text} = {v!r} ({o.direction})" for o, v in zip(spec.objectives, trial.values)]
    return "\n".join(header) + "\n" + tuning_toml(spec.baseline, **_kwargs(dict(trial.params)))


def write_best(spec: Study, study: Any, path: Path) -> Optional[Any]:
    trial = best_trial(spec, study)
    if trial is not None:
        path.write_text(best_toml(spec, trial))
    return trial
