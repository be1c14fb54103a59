#!/usr/bin/env python3
"""Dashboard figures: the delay from a tick's STATE to its point painted on the page's plot,
frames per second shown at 640x360, and the CPU used by the tunesim-dashboard process.

Starts the real daemon (realtime, car driving), the real dashboard and Debian's chromium
(Playwright). A Client of its own stamps each STATE's arrival (wall clock, ms); the page
stamps the last tick of each batch when the browser paints it (requestAnimationFrame,
window.dash.plotted). Same host, same clock: delay = painted - arrived. It prints figures;
it asserts nothing. The daemon uses an LCM port of its own, so it runs beside other daemons:

    build/venv/bin/python bench/dashboard_bench.py --seconds 20
"""

from __future__ import annotations

import argparse
import pathlib
import statistics
import sys
import tempfile
import threading
import time

REPO = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "clients" / "python" / "tests"))

import psutil  # noqa: E402

import _client_daemon as support  # noqa: E402
from _dashboard_support import Dashboard, launch_chromium, wait_ready  # noqa: E402


def pct(values, q):
    v = sorted(values)
    return v[min(len(v) - 1, int(q * len(v)))] if v else float("nan")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=20.0, help="measured window, s")
    ap.add_argument("--max-fps", type=float, default=10.0, help="the dashboard's --max-fps")
    a = ap.parse_args()
    from playwright.sync_api import sync_playwright

    work = pathlib.Path(tempfile.mkdtemp(prefix="dashboard-bench-"))
    daemon = support.Daemon(work, "dash-bench", support.session_port() + 12)
    arrived: dict[int, float] = {}
    lock = threading.Lock()

    def stamp(s):
        with lock:
            arrived[int(s.tick)] = time.time() * 1000.0

    dash = None
    try:
        with daemon.client(timeout_s=30) as c:
            wait_ready(daemon)
            c.on_state(stamp)
            dash = Dashboard(daemon, work, ("--max-fps", str(a.max_fps)))
            proc = psutil.Process(dash.process.pid)
            with sync_playwright() as p:
                browser = launch_chromium(p)
                page = browser.new_page(viewport={"width": 1700, "height": 1000})
                page.goto(dash.url)
                page.wait_for_function("window.dash && window.dash.tick >= 0", timeout=60000)
                c.send_input(throttle=0.5, steer=0.05)
                c.play()
                page.wait_for_function("window.dash.frames >= 1", timeout=120000)
                time.sleep(2.0)  # warm
                page.evaluate("window.dash.plotted = []")
                frames0 = page.evaluate("window.dash.frames")
                cpu0, t0 = proc.cpu_times(), time.monotonic()
                time.sleep(a.seconds)
                cpu1, t1 = proc.cpu_times(), time.monotonic()
                frames1 = page.evaluate("window.dash.frames")
                plotted = page.evaluate("window.dash.plotted")
                browser.close()
            c.pause()
    finally:
        if dash:
            dash.stop()
        daemon.stop()
    with lock:
        delays = [ms - arrived[t] for t, ms in plotted if t in arrived]
    wall = t1 - t0
    cpu = (cpu1.user - cpu0.user + cpu1.system - cpu0.system) / wall * 100.0
    print(f"dashboard bench: {wall:.1f} s, STATE at the daemon's default 100 Hz, realtime, --max-fps {a.max_fps}")
    print(f"  tick -> painted on the plot: n = {len(delays)}, p50 {pct(delays, 0.5):.1f} ms, "
          f"p90 {pct(delays, 0.9):.1f} ms, p99 {pct(delays, 0.99):.1f} ms, max {max(delays, default=float('nan')):.1f} ms"
          f" (mean {statistics.fmean(delays) if delays else float('nan'):.1f})")
    print(f"  frames shown at 640x360: {(frames1 - frames0) / wall:.2f} per s ({frames1 - frames0} in {wall:.1f} s)")
    print(f"  tunesim-dashboard CPU: {cpu:.1f} % of one core")
    return 0


if __name__ == "__main__":
    sys.exit(main())
