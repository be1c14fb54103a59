"""report.md: what was searched, the best tuning against the baseline, failures, and the plots."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Optional

from .outputs import complete, feasible, info
from .spec import Study
from .storage import dashboard_command, location


def _fmt(v: Any) -> str:
    return f"{v:.6g}" if isinstance(v, float) else str(v)


def write(spec: Study, study: Any, best: Optional[Any], baseline: Optional[dict[str, Any]], plots: list[str],
          path: Path) -> None:
    import optuna

    trials = study.get_trials(deepcopy=False)
    failed = [t for t in trials if t.state == optuna.trial.TrialState.FAIL]
    done = complete(study)
    lines = [f"# Study {spec.name}", ""]
    if spec.description:
        lines += [spec.description, ""]
    lines += [f"- manoeuvres: {', '.join(spec.manoeuvre_names)}; baseline: {spec.baseline or 'built-in defaults'}",
              f"- sampler {spec.sampler}, seed {spec.seed}, batch {spec.batch}; {len(done)} complete trials "
              f"({sum(feasible(spec, t) for t in done)} feasible), {len(failed)} failed",
              "- objectives: " + "; ".join(f"{o.direction} {o.expr.text}" for o in spec.objectives),
              "- constraints: " + ("; ".join(c.text for c in spec.constraints) or "none"),
              "- search space: " + "; ".join(f"{d.key} in [{d.low:g}, {d.high:g}]" for d in spec.dimensions), ""]
    if best is None:
        lines += ["No complete trial satisfies the constraints: there is no best.toml.", ""]
    else:
        lines += [f"## Best: trial {best.number} (best.toml)", "", "| | baseline | best |", "|---|---|---|"]
        base_params = baseline.get("params", {}) if baseline else {}
        base_metrics = baseline.get("metrics", {}) if baseline else {}
        for d in spec.dimensions:
            lines.append(f"| {d.key} | {_fmt(base_params.get(d.key, ''))} | {_fmt(best.params[d.key])} |")
        metrics = info(best)["metrics"]
        for o in spec.objectives:
            lines.append(f"| {o.expr.text} ({o.direction}) | {_fmt(o.expr.value(base_metrics)) if baseline else ''} | "
                         f"{_fmt(o.expr.value(metrics))} |")
        for c in spec.constraints:
            lines.append(f"| {c.text} | {_fmt(c.expr.value(base_metrics)) if baseline else ''} | "
                         f"{_fmt(c.expr.value(metrics))} |")
        lines.append("")
    if failed:
        lines += ["## Failed trials", ""]
        lines += [f"- trial {t.number}: {t.user_attrs.get('fail_reason', 'unknown')}" for t in failed[:20]]
        if len(failed) > 20:
            lines.append(f"- ... and {len(failed) - 20} more (trials.csv)")
        lines.append("")
    lines += ["## Plots", ""]
    lines += [f"![{p}]({p})" for p in plots]
    stored = Path(location(path.parent).name)
    lines += ["", f"All trials: [trials.csv](trials.csv); Optuna storage: `{stored}` (`{dashboard_command(stored)}`)."]
    path.write_text("\n".join(lines) + "\n")
