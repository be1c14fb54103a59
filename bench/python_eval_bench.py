"""Lap evaluations per second from Python: tunesim.evaluate("lap") one after another (one core),
and evaluate_many with 1 and 2 threads. Prints figures; asserts nothing.

    build/venv/bin/python bench/python_eval_bench.py [--laps 8]
"""

import argparse
import time

import tunesim


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--laps", type=int, default=8)
    args = ap.parse_args()
    first = tunesim.evaluate("lap")
    print(f"lap: {first['simulated_s']:.2f} s simulated, lap_time_s {first['metrics'].get('lap_time_s')}")

    w0, c0 = time.perf_counter(), time.process_time()
    for _ in range(args.laps):
        tunesim.evaluate("lap")
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    print(f"evaluate, one after another: {args.laps / wall:.2f} laps/s wall, {args.laps / cpu:.2f} laps/s per CPU-second")

    pairs = [("lap", None)] * args.laps
    for threads in (1, 2):
        w0, c0 = time.perf_counter(), time.process_time()
        tunesim.evaluate_many(pairs, threads=threads)
        wall, cpu = time.perf_counter() - w0, time.process_time() - c0
        print(f"evaluate_many, {threads} thread(s): {args.laps / wall:.2f} laps/s wall, "
              f"{args.laps / cpu:.2f} laps/s per CPU-second")


if __name__ == "__main__":
    main()
