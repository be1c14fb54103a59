#!/usr/bin/env python3
"""Lap evaluations through the study path (Optuna + Dask + tunesim.evaluate_variants) with 1 and 2
worker processes, against evaluate() called in-process; and the scheduler's overhead per trial.

    build/venv/bin/python bench/study_bench.py [--trials 48] [--batch 8] [--per-task N] [--repeats 1]

Figures (printed, not asserted):
- in-process: lap evaluations per CPU second on one core (tunesim.evaluate, no Dask, no Optuna);
- study path, W workers: laps per wall second end to end (ask, Dask, evaluate, tell in the journal
  storage), the speedup of 2 workers over 1 (wall: on a shared machine it depends on the load, so
  the load average is printed beside every run), and laps per CPU second of evaluation;
- overhead per trial: CPU seconds of the driver process (Optuna, the journal storage, the embedded
  scheduler and client) and of the worker processes beyond the evaluations themselves (Dask's
  worker loop, heartbeats, (de)serialisation), over the evaluations' CPU seconds. Everything from
  opening (creating) the study to the last tell counts; the cluster's start-up, the workers'
  first import of tunesim and the driver's import of Optuna, once per process, do not;
- Dask's background CPU with nothing to run (ms per wall second, driver + workers, measured for
  a few seconds after the run) and the share of the run's overhead it would explain: it is paid
  per wall second, so on a loaded machine, where trials take longer, it is most of the overhead.
With --repeats N the 1- and 2-worker runs alternate N times and the medians are printed last."""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Optional

IDLE_S = 3.0

STUDY = """
name = "bench"
manoeuvres = ["lap"]
trials = {trials}
seed = 1
batch = {batch}
sampler = "{sampler}"
[parameters]
"suspension.damping_factor" = {{ low = 0.3, high = 0.9 }}
"tyre.friction_coefficient" = {{ low = 0.9, high = 1.3 }}
[[objectives]]
metric = "lap.lap_time_s"
"""


def load() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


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


def study_path(workers: int, trials: int, batch: int, per_task: Optional[int], sampler: str) -> dict[str, float]:
    """One embedded-cluster run: trials per wall second, and CPU seconds of the evaluations, of
    the worker processes and of the driver process (Optuna, storage, the in-process scheduler)."""
    import optuna  # noqa: F401  (imported before the clock starts: a start-up cost, not a trial's)

    from tunesim.study import driver, spec
    from tunesim.study.execute import Executor

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "bench.toml"
        path.write_text(STUDY.format(trials=trials, batch=batch, sampler=sampler))
        s = spec.load(path)
        with Executor(None, workers) as ex:
            ex.client.run(lambda: __import__("tunesim").evaluate("settle"))  # warm every worker's import
            workers_before = sum(ex.client.run(_cpu_s).values())
            driver_before, t0 = _cpu_s(), time.perf_counter()
            study = driver.run(s, Path(tmp) / "out", ex, per_task=per_task)
            wall, driver_cpu = time.perf_counter() - t0, _cpu_s() - driver_before
            workers_cpu = sum(ex.client.run(_cpu_s).values()) - workers_before
            # Dask's background work with nothing to run (heartbeats, periodic checks), after the
            # run: a cost per wall second, so it weighs more per trial the slower a loaded machine
            # runs the trials. A rough figure (a few seconds; its own CPU readings cost a little).
            idle_t0, idle_driver, idle_workers = time.perf_counter(), _cpu_s(), sum(ex.client.run(_cpu_s).values())
            time.sleep(IDLE_S)
            idle_s = time.perf_counter() - idle_t0
            idle_driver = (_cpu_s() - idle_driver) / idle_s
            idle_workers = (sum(ex.client.run(_cpu_s).values()) - idle_workers) / idle_s
        done = [t for t in study.get_trials(deepcopy=False) if t.state.name == "COMPLETE"]
    evaluation_cpu = sum(t.user_attrs["result"]["cpu_s"] for t in done)
    return {"rate": len(done) / wall, "wall_s": wall, "evaluation_cpu_s": evaluation_cpu / len(done),
            "overhead": (driver_cpu + workers_cpu - evaluation_cpu) / evaluation_cpu,
            "driver_share": driver_cpu / evaluation_cpu,
            "worker_share": (workers_cpu - evaluation_cpu) / evaluation_cpu,
            "driver_ms_per_trial": driver_cpu / len(done) * 1000, "per_cpu_s": len(done) / evaluation_cpu,
            "idle_driver_ms_per_s": idle_driver * 1000, "idle_workers_ms_per_s": idle_workers * 1000,
            "idle_share": (idle_driver + idle_workers) * wall / evaluation_cpu}


def report(label: str, r: dict[str, float], workers: int) -> str:
    return (f"{label}, {workers} worker(s): {r['rate']:.2f} laps per wall second ({r['rate'] / workers:.2f} per worker); "
            f"{r['per_cpu_s']:.2f} laps per CPU second of evaluation ({r['evaluation_cpu_s'] * 1000:.0f} ms CPU each); "
            f"overhead {r['overhead'] * 100:.1f} % of the evaluation CPU time (driver: Optuna + storage + scheduler "
            f"{r['driver_share'] * 100:.1f} %, {r['driver_ms_per_trial']:.1f} ms per trial; workers beyond the "
            f"evaluations {r['worker_share'] * 100:.1f} %; Dask's background with nothing to run: "
            f"{r['idle_driver_ms_per_s']:.1f} + {r['idle_workers_ms_per_s']:.1f} ms CPU per wall second in the driver + "
            f"workers, about {r['idle_share'] * 100:.1f} % over this run's {r['wall_s']:.1f} s)")


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--trials", type=int, default=48)
    p.add_argument("--batch", type=int, default=8)
    p.add_argument("--per-task", type=int, help="trials per Dask task (default: the study driver's, the batch over the workers)")
    p.add_argument("--sampler", default="random", help="the study's sampler (random, tpe, ...)")
    p.add_argument("--repeats", type=int, default=1, help="alternating 1- and 2-worker runs; medians at the end")
    p.add_argument("--in-process", type=int, default=16, help="in-process laps")
    a = p.parse_args()
    print(f"load average before: {load()} on {os.cpu_count()} cores; trials {a.trials}, batch {a.batch}, "
          f"trials per task {a.per_task or 'batch / workers'}, sampler {a.sampler}", flush=True)
    rate0 = in_process(a.in_process)
    print(f"in-process: {rate0:.2f} lap evaluations per CPU second on one core ({1000 / rate0:.0f} ms CPU each) "
          f"(load {load()})", flush=True)
    runs: dict[int, list[dict[str, float]]] = {1: [], 2: []}
    speedups = []
    for i in range(a.repeats):
        for workers in (1, 2):
            before = load()
            r = study_path(workers, a.trials, a.batch, a.per_task, a.sampler)
            runs[workers].append(r)
            print(f"{report(f'run {i + 1}', r, workers)} (load before {before}, after {load()})", flush=True)
        speedups.append(runs[2][-1]["rate"] / runs[1][-1]["rate"])
        print(f"run {i + 1}: speedup 2 workers / 1: {speedups[-1]:.2f}x", flush=True)
    if a.repeats > 1:
        for workers in (1, 2):
            median = {k: statistics.median(r[k] for r in runs[workers]) for k in runs[workers][0]}
            print(report(f"median of {a.repeats}", median, workers))
        print(f"median speedup 2 workers / 1: {statistics.median(speedups):.2f}x "
              f"(runs: {', '.join(f'{s:.2f}' for s in speedups)})")
    print(f"load average after: {load()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
