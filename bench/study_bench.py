#!/usr/bin/env python3
"""Lap evaluations through the study path (Optuna + Dask + tunesim.evaluate) with 1 and 2 worker
processes, against evaluate() called in-process; and the scheduler's overhead per trial.

    build/venv/bin/python bench/study_bench.py [--trials 48] [--batch 8] [--per-task 1]

Figures (printed, not asserted):
- in-process: lap evaluations per CPU second on one core (tunesim.evaluate, no Dask, no Optuna);
- study path, W workers: laps per wall second end to end (ask, Dask, evaluate, tell in SQLite),
  the speedup of 2 workers over 1 (wall: on a shared machine it depends on the load), and laps
  per CPU second of evaluation;
- overhead per trial: CPU seconds of the driver process (Optuna, SQLite, the embedded
  scheduler) and of the worker processes beyond the evaluations themselves, over the
  evaluations' CPU seconds;
- the machine's load average before and after (the machine may be shared)."""

from __future__ import annotations

import argparse
import os
import resource
import sys
import tempfile
import time
from pathlib import Path

STUDY = """
name = "bench"
manoeuvres = ["lap"]
trials = {trials}
seed = 1
batch = {batch}
sampler = "random"
[parameters]
"suspension.damping_factor" = {{ low = 0.3, high = 0.9 }}
"tyre.friction_coefficient" = {{ low = 0.9, high = 1.3 }}
[[objectives]]
metric = "lap.lap_time_s"
"""


def in_process(n: int) -> float:
    import tunesim

    tunesim.evaluate("lap")  # warm: file reads, first allocation
    t0 = time.process_time()
    for i in range(n):
        tunesim.evaluate("lap", suspension__damping_factor=0.3 + 0.6 * i / n)
    return n / (time.process_time() - t0)


def _cpu_s() -> float:
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def study_path(workers: int, trials: int, batch: int, per_task: int) -> dict[str, float]:
    """One embedded-cluster run: trials per wall second, and CPU seconds of the evaluations, of
    the worker processes and of the driver process (Optuna, SQLite, the in-process scheduler)."""
    from tunesim.study import driver, spec
    from tunesim.study.execute import Executor

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "bench.toml"
        path.write_text(STUDY.format(trials=trials, batch=batch))
        s = spec.load(path)
        with Executor(None, workers) as ex:
            ex.client.run(lambda: __import__("tunesim").evaluate("settle"))  # warm every worker's import
            workers_before = sum(ex.client.run(_cpu_s).values())
            driver_before, t0 = _cpu_s(), time.perf_counter()
            study = driver.run(s, Path(tmp) / "out", ex, per_task=per_task)
            wall, driver_cpu = time.perf_counter() - t0, _cpu_s() - driver_before
            workers_cpu = sum(ex.client.run(_cpu_s).values()) - workers_before
        done = [t for t in study.get_trials(deepcopy=False) if t.state.name == "COMPLETE"]
    evaluation_cpu = sum(t.user_attrs["result"]["cpu_s"] for t in done)
    return {"rate": len(done) / wall, "evaluation_cpu_s": evaluation_cpu / len(done),
            "overhead": (driver_cpu + workers_cpu - evaluation_cpu) / evaluation_cpu,
            "driver_share": driver_cpu / evaluation_cpu, "per_cpu_s": len(done) / evaluation_cpu}


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--trials", type=int, default=48)
    p.add_argument("--batch", type=int, default=8)
    p.add_argument("--per-task", type=int, default=1)
    p.add_argument("--in-process", type=int, default=16, help="in-process laps")
    a = p.parse_args()
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())} on {os.cpu_count()} cores")
    rate0 = in_process(a.in_process)
    print(f"in-process: {rate0:.2f} lap evaluations per CPU second on one core ({1000 / rate0:.0f} ms CPU each)")
    rates = {}
    for workers in (1, 2):
        r = study_path(workers, a.trials, a.batch, a.per_task)
        rates[workers] = r["rate"]
        print(f"study path, {workers} worker(s): {r['rate']:.2f} laps per wall second "
              f"({r['rate'] / workers:.2f} per worker); {r['per_cpu_s']:.2f} laps per CPU second of evaluation "
              f"({r['evaluation_cpu_s'] * 1000:.0f} ms CPU each); overhead {r['overhead'] * 100:.1f} % of the "
              f"evaluation CPU time (driver: Optuna + SQLite + scheduler {r['driver_share'] * 100:.1f} %, the rest "
              f"in the workers' Dask) (batch {a.batch}, {a.per_task} trial(s) per task)")
    print(f"speedup 2 workers / 1: {rates[2] / rates[1]:.2f}x")
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
