"""Sim.step from Python: ticks per second on the gym circuit driven by the path follower at
100 Hz (inputs set from Python every 10 ticks), the workload of build/bin/tunesim-bench, and
tunesim-bench itself for comparison when it is built. Prints figures; asserts nothing.

    build/venv/bin/python bench/python_sim_bench.py [--ticks 300000] [--repeats 5]
"""

import argparse
import json
import statistics
import subprocess
import time
from pathlib import Path

import tunesim

REPO = Path(__file__).resolve().parents[1]


def run(ticks: int) -> tuple[float, float, float]:
    """Ticks per second of one run: (CPU in the step calls only, as tunesim-bench times its
    bursts; wall of the whole loop; CPU of the whole loop, path follower and set_input included)."""
    sim = tunesim.Sim("gym")
    core = sim._core  # the bench measures the binding, so it calls what Sim.step and set_input call
    clock = time.thread_time
    stepping = 0.0
    w0, c0 = time.perf_counter(), clock()
    for _ in range(ticks // 10):
        core.set_input(*core.path_follower_inputs())
        s0 = clock()
        core.step(10)
        stepping += clock() - s0
        if core.lap_completed:
            sim = tunesim.Sim("gym")
            core = sim._core
    wall, cpu = time.perf_counter() - w0, clock() - c0
    return ticks / stepping, ticks / wall, ticks / cpu


def run_public_api(ticks: int) -> float:
    """CPU ticks per second through the documented methods (Sim.set_input / Sim.step)."""
    sim = tunesim.Sim("gym")
    c0 = time.thread_time()
    for _ in range(ticks // 10):
        sim.set_input(*sim.path_follower_inputs())
        sim.step(10)
        if sim.lap_completed:
            sim = tunesim.Sim("gym")
    return ticks / (time.thread_time() - c0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ticks", type=int, default=300000)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    # Medians, as tunesim-bench reports them. Unlike tunesim-bench, the Python figures include the
    # path follower's time (it is called from Python between the steps).
    figures = [run(args.ticks) for _ in range(args.repeats)]
    step_cpu = statistics.median(f[0] for f in figures)
    wall = statistics.median(f[1] for f in figures)
    cpu = statistics.median(f[2] for f in figures)
    public = statistics.median(run_public_api(args.ticks) for _ in range(args.repeats))
    print(f"python step(10) calls only:    {step_cpu:,.0f} ticks/s CPU (median of {args.repeats}; timed like tunesim-bench's bursts)")
    print(f"python whole loop (core):      {cpu:,.0f} ticks/s CPU, {wall:,.0f} wall (path follower + set_input + step)")
    print(f"python whole loop (Sim):       {public:,.0f} ticks/s CPU (Sim.set_input / Sim.step wrappers)")
    bench = REPO / "build" / "bin" / "tunesim-bench"
    if bench.is_file():
        out = subprocess.run([str(bench), "--ticks", str(args.ticks), "--repeats", str(args.repeats), "--json"], cwd=REPO,
                             capture_output=True, text=True, check=True).stdout
        cpp = json.loads(out)
        print(f"tunesim-bench:                 {cpp['ticks_per_s']:,.0f} ticks/s wall, {cpp['cpu_ticks_per_s']:,.0f} ticks/s CPU")
        ref = cpp["cpu_ticks_per_s"]
        print(f"python / C++ (CPU):            {step_cpu / ref:.3f} step calls, {cpu / ref:.3f} whole loop (core), "
              f"{public / ref:.3f} whole loop (Sim)")


if __name__ == "__main__":
    main()
