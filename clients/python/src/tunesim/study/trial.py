"""What a Dask worker runs: the study's manoeuvres for a group of trials' parameters, one
tunesim.evaluate_variants call per trial (its parameters over the study's baseline; the GIL is
released; the metrics are tunesim-eval's, bit-identical on any worker). Plain functions and data
only, so the task pickles small and any `dask worker` with the tunesim package installed can run it.

Fault injection for the tests (a worker that dies mid-trial): TUNESIM_STUDY_DIE_ON_TRIAL =
"NUMBER:TIMES:COUNT_FILE[,...]" makes the worker process kill itself with SIGKILL when it starts
that trial, the first TIMES times (counted in COUNT_FILE, shared by all workers of the host)."""

from __future__ import annotations

import math
import os
import signal
import time
from typing import Any, Optional

from .objectives import flatten_report, manoeuvre_name

DIE_ENV = "TUNESIM_STUDY_DIE_ON_TRIAL"


def _maybe_die(number: int) -> None:
    for spec in filter(None, os.environ.get(DIE_ENV, "").split(",")):
        trial, times, count_file = spec.split(":", 2)
        if int(trial) != number:
            continue
        with open(count_file, "ab") as f:
            f.write(b"x")
            f.flush()
            deaths = f.tell()
        if deaths <= int(times):
            os.kill(os.getpid(), signal.SIGKILL)


def _worker_name() -> str:
    try:
        from distributed import get_worker

        return get_worker().address
    except (ImportError, ValueError):
        return "local"


def _kwargs(params: dict[str, float]) -> dict[str, float]:
    """Designer keys as tuning_report's keyword arguments (suspension__damping_factor)."""
    return {k.replace(".", "__"): v for k, v in params.items()}


def run_trials(manoeuvres: list[str], baseline: Optional[str], trials: list[tuple[int, dict[str, float]]]) -> list[dict[str, Any]]:
    """For each (number, params): {"number", "metrics": {"bump.max_compression_fraction": ...,
    "stability....": ...}, "error": None or the reason, "worker", "seconds" (wall), "cpu_s" (the worker process's CPU
    time), "simulated_s"}."""
    from tunesim import evaluate_variants, tuning_report

    worker = _worker_name()
    out = []
    for number, params in trials:
        _maybe_die(number)
        start, start_cpu = time.perf_counter(), time.process_time()
        result: dict[str, Any] = {"number": number, "metrics": {}, "error": None, "worker": worker,
                                  "simulated_s": 0.0}
        try:
            result["metrics"].update(flatten_report(tuning_report(baseline, **_kwargs(params))))
            for m, r in zip(manoeuvres, evaluate_variants(manoeuvres, [params], baseline, errors="return")[0]):
                if "error" in r:
                    raise ValueError(r["error"])
                name = manoeuvre_name(m)
                for k, v in r["metrics"].items():
                    result["metrics"][f"{name}.{k}"] = float(v) if v is not None else math.nan
                result["simulated_s"] += float(r["simulated_s"])
        except ValueError as e:
            result["error"] = str(e)
        result["seconds"] = time.perf_counter() - start
        result["cpu_s"] = time.process_time() - start_cpu
        out.append(result)
    return out
