"""tunesim-study: runs a study file's search on Dask and writes its outputs.

Exit status: 0 done (with a best.toml when a trial satisfies the constraints), 1 no feasible
trial, 2 bad input (study file, options, unreachable scheduler)."""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from pathlib import Path
from typing import Any, Optional

from .errors import StudyError


def _args(argv: Optional[list[str]]) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog="tunesim-study", description="Search designer parameters with Optuna, trials on Dask.")
    p.add_argument("study", help="study file (TOML; clients/python/STUDY_FORMAT.md)")
    p.add_argument("--out", help="output folder (default: ./NAME.study); an existing one is resumed")
    p.add_argument("--trials", type=int, help="override the study's number of trials")
    p.add_argument("--seed", type=int, help="override the study's seed")
    p.add_argument("--batch", type=int, help="trials asked, run and told together (default: the study's, else 4)")
    p.add_argument("--workers", type=int, help="embedded cluster: worker processes (default: one per core)")
    p.add_argument("--scheduler", help="an existing Dask scheduler, tcp://HOST:PORT, instead of the embedded cluster")
    p.add_argument("--per-task", type=int, help="trials per Dask task (default: the batch spread evenly over the workers)")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots and the telemetry runs")
    p.add_argument("--json", action="store_true", help="print a JSON summary on stdout")
    p.add_argument("--quiet", action="store_true", help="no progress line")
    return p.parse_args(argv)


def _check(name: str, value: Optional[int], low: int, high: int) -> None:
    if value is not None and not low <= value <= high:
        raise StudyError(f"--{name} = {value} is not allowed: must be in [{low}, {high}]")


def _spec(a: argparse.Namespace) -> Any:
    from . import spec as specs

    _check("trials", a.trials, 1, specs.MAX_TRIALS)
    _check("seed", a.seed, 0, 2**32 - 1)
    _check("batch", a.batch, 1, 1024)
    _check("workers", a.workers, 1, 256)
    _check("per-task", a.per_task, 1, 1024)
    s = specs.load(a.study)
    changes = {k: v for k, v in (("trials", a.trials), ("seed", a.seed), ("batch", a.batch)) if v is not None}
    return dataclasses.replace(s, **changes) if changes else s


def baseline_result(spec: Any) -> dict[str, Any]:
    from tunesim import parameter

    from .trial import run_trials

    r = run_trials(spec.manoeuvres, spec.baseline, [(-1, {})])[0]
    if spec.baseline is None:
        r["params"] = {d.key: parameter(d.key)["default"] for d in spec.dimensions}
    return r


def write_outputs(spec: Any, study: Any, out: Path, plots_too: bool) -> dict[str, Any]:
    from . import outputs, plots, report

    outputs.write_trials_csv(spec, study, out / "trials.csv")
    best = outputs.write_best(spec, study, out / "best.toml")
    base = baseline_result(spec)
    base_values = None if base["error"] else [o.expr.value(base["metrics"]) for o in spec.objectives]
    made: list[str] = []
    if plots_too:
        plots.objective_history(spec, study, base_values, out / "objective_history.png")
        made.append("objective_history.png")
        if plots.pareto(spec, study, base_values, out / "pareto_front.png"):
            made.append("pareto_front.png")
        if plots.importance(spec, study, out / "param_importance.png"):
            made.append("param_importance.png")
        if best is not None:
            plots.telemetry(spec, dict(best.params), out / "telemetry.png")
            made.append("telemetry.png")
    report.write(spec, study, best, None if base["error"] else base, made, out / "report.md")
    return {"best": best, "baseline": base, "baseline_values": base_values, "plots": made}


def main(argv: Optional[list[str]] = None) -> int:
    a = _args(argv)
    try:
        spec = _spec(a)
        return _run(a, spec)
    except StudyError as e:
        print(f"tunesim-study: error: {e}", file=sys.stderr)
        return 2


def _run(a: argparse.Namespace, spec: Any) -> int:
    from . import driver
    from .execute import Executor
    from .progress import Progress

    out = Path(a.out) if a.out else Path(f"{spec.name}.study")
    with Executor(a.scheduler, a.workers) as ex:
        study = driver.open_study(spec, out)
        done_before = sum(1 for t in study.get_trials(deepcopy=False) if driver.counted(t))
        progress = None if a.quiet else Progress(spec, done_before)
        if not a.quiet:
            where = a.scheduler or f"an embedded cluster of {ex.workers} worker processes"
            print(f"study {spec.name}: {spec.trials} trials ({done_before} done) on {where}, batch {spec.batch}, "
                  f"output {out}", file=sys.stderr)
        study = driver.run(spec, out, ex, per_task=a.per_task, progress=progress)
        if progress:
            progress.finish()
    result = write_outputs(spec, study, out, not a.no_plots)
    best = result["best"]
    summary = {"study": spec.name, "out": str(out), "storage": str(driver.storage_path(out)),
               "trials": len(study.get_trials(deepcopy=False)),
               "complete": sum(1 for t in study.get_trials(deepcopy=False) if t.state.name == "COMPLETE"),
               "failed": sum(1 for t in study.get_trials(deepcopy=False) if t.state.name == "FAIL"),
               "objectives": [o.expr.text for o in spec.objectives], "baseline_values": result["baseline_values"],
               "best": None if best is None else {"number": best.number, "values": list(best.values),
                                                  "params": dict(best.params), "file": str(out / "best.toml")},
               "plots": result["plots"]}
    if a.json:
        print(json.dumps(summary, indent=2))
    elif not a.quiet:
        if best is None:
            print("no trial satisfies the constraints; no best.toml", file=sys.stderr)
        else:
            values = ", ".join(f"{o.expr.text} = {v:.6g}" for o, v in zip(spec.objectives, best.values))
            print(f"best: trial {best.number}: {values} -> {out / 'best.toml'}; report {out / 'report.md'}")
    return 0 if best is not None else 1


if __name__ == "__main__":
    sys.exit(main())
