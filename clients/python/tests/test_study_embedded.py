"""A study on the embedded LocalCluster, end to end: the shipped bump_comfort study (40 trials,
2 worker processes) finds a tuning that beats the defaults on its objective within its
constraints, and its best.toml is accepted by tunesim-tune, by the daemon's --tuning and by
`tunesim tune set` against a running daemon."""

from __future__ import annotations

import csv
import json
import math
import subprocess
import tomllib
from pathlib import Path

import pytest
from PIL import Image

from _study import run_study
from conftest import REPO, tool


@pytest.fixture(scope="module")
def bump_study(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict]:
    out = tmp_path_factory.mktemp("bump_comfort") / "out"
    p = run_study(REPO / "data" / "studies" / "bump_comfort.toml", "--out", str(out), "--workers", "2", "--json")
    assert p.returncode == 0, p.stderr
    assert "trials 40/40" in p.stderr  # the progress line reached the end
    return out, json.loads(p.stdout)


def test_forty_trials_beat_the_defaults_within_the_constraints(bump_study: tuple[Path, dict]) -> None:
    out, summary = bump_study
    assert summary["complete"] + summary["failed"] == 40
    best, baseline = summary["best"], summary["baseline_values"][0]
    # The defaults (damping 0.5, ratio 0.2) as the baseline; the best must be strictly better.
    assert best["values"][0] < baseline, (best, baseline)
    rows = list(csv.DictReader(open(out / "trials.csv")))
    assert len(rows) == 40
    row = next(r for r in rows if int(r["number"]) == best["number"])
    # Each constraint of the study file, checked again from the recorded metrics.
    assert float(row["bump.airborne_time_front_left_s"]) <= 0.01
    assert float(row["bump.airborne_time_rear_left_s"]) <= 0.01
    assert abs(float(row["settle.sit_height_error_m"])) <= 0.001
    assert float(row["stability.effective.normal.min_rk4_margin"]) >= 0
    assert float(row["bump.peak_vertical_accel_m_per_s2"]) == best["values"][0]
    # Every trial records its worker and its time; both workers of the cluster did some.
    assert all(r["worker"].startswith("tcp://") and float(r["seconds"]) > 0 for r in rows if r["state"] == "COMPLETE")
    assert len({r["worker"] for r in rows}) == 2


def test_outputs_are_written(bump_study: tuple[Path, dict]) -> None:
    out, summary = bump_study
    for png in ("objective_history.png", "param_importance.png", "telemetry.png"):
        with Image.open(out / png) as im:
            assert im.format == "PNG" and im.size[0] >= 400 and im.size[1] >= 200
    report = (out / "report.md").read_text()
    assert "![telemetry.png](telemetry.png)" in report and f"trial {summary['best']['number']}" in report


def test_best_toml_loads_in_tunesim_tune_and_the_daemon(bump_study: tuple[Path, dict], tmp_path: Path) -> None:
    out, summary = bump_study
    best = out / "best.toml"
    p = subprocess.run([str(tool("tunesim-tune")), str(best), "--json"], capture_output=True, text=True, timeout=60)
    assert p.returncode == 0, p.stdout + p.stderr
    from _client_daemon import Daemon, session_port

    daemon = Daemon(tmp_path, "studybest", session_port() + 1, ("--tuning", str(best)))
    try:
        client = daemon.client()
        daemon.wait_ready(client)
        damping = summary["best"]["params"]["suspension.damping_factor"]
        in_force = tomllib.loads(client.tune_get()["designer_toml"])
        assert in_force["suspension"]["damping_factor"] == damping  # the same double
        # The CLI's `tune set FILE` with the same file: accepted (exit 0).
        cli = subprocess.run([str(tool("tunesim")), "--lcm-url", daemon.url, "--instance", daemon.instance,
                              "--key-file", str(daemon.key_file), "tune", "set", str(best)],
                             capture_output=True, text=True, timeout=60)
        assert cli.returncode == 0, cli.stdout + cli.stderr
        client.close()
    finally:
        daemon.stop()
