#!/usr/bin/env python3
"""Lap evaluations through the study path (Optuna + Dask + tunesim.evaluate) with 1 and 2 worker
processes, against evaluate() called in-process; and the scheduler's overhead per trial.

    build/venv/bin/python bench/study_bench.py [--trials 48] [--batch 8] [--per-task 1]

Figures (printed, not asserted):
- in-process: lap evaluations per second on one core (tunesim.evaluate, no Dask, no Optuna);
- study path, W workers: trials per second end to end (ask, Dask, evaluate, tell in SQLite);
  speedup of 2 workers over 1;
- overhead per trial: (wall time x workers - the workers' evaluation seconds) / evaluation
  seconds, i.e. the share of worker time not spent simulating (Dask round trips, the driver's
  ask / tell and storage, waiting for the batch's slowest trial);
- the machine's load average before and after (the machine may be shared)."""

from __future__ import annotations

import argparse
import os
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
    t0 = time.perf_counter()
    for i in range(n):
        tunesim.evaluate("lap", suspension__damping_factor=0.3 + 0.6 * i / n)
    return n / (time.perf_counter() - t0)


def study_path(workers: int, trials: int, batch: int, per_task: int) -> tuple[float, float, float]:
    """(trials per second, overhead fraction, mean evaluation seconds) of one embedded-cluster run."""
    from tunesim.study import driver, spec
    from tunesim.study.execute import Executor

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "bench.toml"
        path.write_text(STUDY.format(trials=trials, batch=batch))
        s = spec.load(path)
        with Executor(None, workers) as ex:
            ex.client.run(lambda: __import__("tunesim").evaluate("settle"))  # warm every worker's import
            t0 = time.perf_counter()
            study = driver.run(s, Path(tmp) / "out", ex, per_task=per_task)
            wall = time.perf_counter() - t0
        seconds = [t.user_attrs["seconds"] for t in study.get_trials(deepcopy=False) if t.state.name == "COMPLETE"]
    busy = sum(seconds)
    return len(seconds) / wall, (wall * workers - busy) / busy, busy / len(seconds)


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--trials", type=int, default=48)
    p.add_argument("--batch", type=int, default=8)
    p.add_argument("--per-task", type=int, default=1)
    p.add_argument("--in-process", type=int, default=16, help="in-process laps")
    a = p.parse_args()
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())} on {os.cpu_count()} cores")
    rate0 = in_process(a.in_process)
    print(f"in-process: {rate0:.2f} lap evaluations/s on one core ({1000 / rate0:.0f} ms each)")
    rates = {}
    for workers in (1, 2):
        rate, overhead, mean_s = study_path(workers, a.trials, a.batch, a.per_task)
        rates[workers] = rate
        print(f"study path, {workers} worker(s): {rate:.2f} laps/s, {rate / workers:.2f} per worker; "
              f"evaluation {mean_s * 1000:.0f} ms/trial; overhead {overhead * 100:.1f} % of evaluation time "
              f"(batch {a.batch}, {a.per_task} trial(s) per task)")
    print(f"speedup 2 workers / 1: {rates[2] / rates[1]:.2f}x")
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
