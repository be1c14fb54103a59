"""The study's PNG plots (matplotlib, Agg backend: no display needed): objective history, Pareto
front (two or more objectives), parameter importance, and the telemetry of the best tuning over
the baseline's on the first manoeuvre (suspension compression per wheel, speed)."""

from __future__ import annotations

import math
import warnings
from pathlib import Path
from typing import Any, Optional

from .outputs import complete, feasible, pareto_front
from .spec import Study

WHEELS = ("front left", "front right", "rear left", "rear right")
TELEMETRY_RATE_HZ = 200.0


def _plt() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def objective_history(spec: Study, study: Any, baseline: Optional[list[float]], path: Path) -> None:
    plt = _plt()
    trials = complete(study)
    fig, axes = plt.subplots(len(spec.objectives), 1, figsize=(8, 3.2 * len(spec.objectives)), squeeze=False)
    for i, (objective, ax) in enumerate(zip(spec.objectives, axes[:, 0])):
        ok = [t for t in trials if feasible(spec, t)]
        bad = [t for t in trials if not feasible(spec, t)]
        ax.scatter([t.number for t in ok], [t.values[i] for t in ok], s=14, label="feasible")
        if bad:
            ax.scatter([t.number for t in bad], [t.values[i] for t in bad], s=14, facecolors="none",
                       edgecolors="tab:red", label="breaks a constraint")
        best, xs, ys = None, [], []
        for t in ok:
            v = t.values[i]
            if best is None or (v < best if objective.direction == "minimize" else v > best):
                best = v
            xs.append(t.number)
            ys.append(best)
        if xs:
            ax.step(xs, ys, where="post", color="tab:green", label="best so far")
        if baseline is not None and math.isfinite(baseline[i]):
            ax.axhline(baseline[i], color="grey", linestyle="--", label="baseline")
        ax.set_xlabel("trial")
        ax.set_ylabel(objective.expr.text)
        ax.set_title(f"{objective.direction} {objective.expr.text}")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def pareto(spec: Study, study: Any, baseline: Optional[list[float]], path: Path) -> bool:
    if len(spec.objectives) < 2:
        return False
    plt = _plt()
    trials = [t for t in complete(study) if feasible(spec, t)]
    front = sorted(pareto_front(spec, trials), key=lambda t: t.values[0])
    fig, ax = plt.subplots(figsize=(7, 5))
    ax.scatter([t.values[0] for t in trials], [t.values[1] for t in trials], s=14, color="tab:blue", label="feasible trials")
    ax.plot([t.values[0] for t in front], [t.values[1] for t in front], "o-", color="tab:orange", label="Pareto front")
    if baseline is not None:
        ax.scatter([baseline[0]], [baseline[1]], marker="*", s=150, color="black", label="baseline")
    ax.set_xlabel(f"{spec.objectives[0].expr.text} ({spec.objectives[0].direction})")
    ax.set_ylabel(f"{spec.objectives[1].expr.text} ({spec.objectives[1].direction})")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return True


def importance(spec: Study, study: Any, path: Path) -> bool:
    """PED-ANOVA importances of the parameters for the first objective (Optuna's evaluator that
    needs no further package; fANOVA would need scikit-learn)."""
    import optuna

    if len(complete(study)) < 4 or len(spec.dimensions) < 1:
        return False
    sign = 1.0 if spec.objectives[0].direction == "minimize" else -1.0  # PED-ANOVA looks for low values
    with warnings.catch_warnings():  # its notes on few trials and on the target's sign
        warnings.simplefilter("ignore")
        values = optuna.importance.get_param_importances(
            study, evaluator=optuna.importance.PedAnovaImportanceEvaluator(), target=lambda t: sign * t.values[0])
    plt = _plt()
    names = list(values)[::-1]
    fig, ax = plt.subplots(figsize=(7, 0.5 * len(names) + 1.5))
    ax.barh(names, [values[n] for n in names], color="tab:purple")
    ax.set_xlabel(f"importance for {spec.objectives[0].expr.text}")
    ax.set_title("parameter importance (PED-ANOVA)")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return True


def telemetry(spec: Study, best_params: dict[str, float], path: Path) -> None:
    from tunesim import evaluate

    from .trial import _kwargs

    manoeuvre = spec.manoeuvres[0]
    base = evaluate(manoeuvre, spec.baseline, telemetry_rate_hz=TELEMETRY_RATE_HZ)["telemetry"]
    best = evaluate(manoeuvre, spec.baseline, telemetry_rate_hz=TELEMETRY_RATE_HZ, **_kwargs(best_params))["telemetry"]
    plt = _plt()
    fig, axes = plt.subplots(3, 2, figsize=(11, 8), sharex=True)
    cells = list(axes.flat)
    for w, name in enumerate(WHEELS):
        ax = cells[w]
        ax.plot(base["t_s"], base["compression_fraction"][:, w], color="grey", label="baseline")
        ax.plot(best["t_s"], best["compression_fraction"][:, w], color="tab:blue", label="best")
        ax.set_ylabel("compression fraction")
        ax.set_title(f"suspension {name}")
        ax.grid(alpha=0.3)
    ax = cells[4]
    ax.plot(base["t_s"], base["speed_m_per_s"], color="grey", label="baseline")
    ax.plot(best["t_s"], best["speed_m_per_s"], color="tab:blue", label="best")
    ax.set_ylabel("speed m/s")
    ax.set_title("speed")
    ax.grid(alpha=0.3)
    ax = cells[5]
    ax.plot(base["t_s"], base["height_m"], color="grey", label="baseline")
    ax.plot(best["t_s"], best["height_m"], color="tab:blue", label="best")
    ax.set_ylabel("body height m")
    ax.set_title("body height")
    ax.grid(alpha=0.3)
    for ax in cells[4:]:
        ax.set_xlabel("time s")
    cells[0].legend(fontsize=8)
    fig.suptitle(f"{spec.manoeuvre_names[0]}: best tuning vs baseline")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
