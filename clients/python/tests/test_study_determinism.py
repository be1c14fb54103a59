"""Determinism, resume and worker deaths of tunesim-study on the embedded cluster.

- With a fixed seed and --batch, 1 and 2 worker processes give the same trials (numbers,
  parameters, values, every metric's bits), whatever order the workers finish in.
- kill -9 of the driver mid-study loses nothing that was told: the resumed study keeps every
  trial that had finished and completes the rest.
- A worker killed mid-trial: the trial runs again once (attempts 2) and completes with the same
  metrics as an undisturbed run; killed twice, it is marked failed with the reason and the study
  goes on, while the trial that shared its task completes in a task of its own."""

from __future__ import annotations

import os
import signal
import subprocess
import time
from pathlib import Path

import psutil

from _study import info, outcome, run_study, stored_trials, study_command, write_study

STUDY = """
name = "det"
manoeuvres = ["settle", "bump"]
trials = 12
seed = 11
sampler = "tpe"
constraints = ["abs(settle.sit_height_error_m) <= 0.001"]
[parameters]
"suspension.damping_factor" = { low = 0.1, high = 1.0 }
"suspension.min_compression_ratio" = { low = 0.05, high = 0.5 }
[[objectives]]
metric = "bump.peak_vertical_accel_m_per_s2"
"""


def test_batch_results_do_not_depend_on_the_number_of_workers(tmp_path: Path) -> None:
    study = write_study(tmp_path / "det.toml", STUDY)
    runs = {}
    for workers in ("1", "2"):
        out = tmp_path / f"w{workers}"
        p = run_study(study, "--out", str(out), "--workers", workers, "--batch", "4", "--no-plots", "--quiet")
        assert p.returncode == 0, p.stderr
        runs[workers] = stored_trials(out, "det")
    assert len(runs["1"]) == 12
    assert outcome(runs["1"]) == outcome(runs["2"])
    assert len({info(t)["worker"] for t in runs["2"]}) == 2
    # A different batch size asks differently: the check above is not vacuous.
    out = tmp_path / "b3"
    run_study(study, "--out", str(out), "--workers", "2", "--batch", "3", "--no-plots", "--quiet")
    assert outcome(stored_trials(out, "det")) != outcome(runs["1"])


def _complete(out: Path) -> int:
    if not (out / "study.journal").exists():
        return 0
    try:
        return sum(t.state.name == "COMPLETE" for t in stored_trials(out, "det"))
    except KeyError:  # the driver has not created the study yet
        return 0


def test_resume_after_kill_9_of_the_driver(tmp_path: Path) -> None:
    study = write_study(tmp_path / "det.toml", STUDY.replace("trials = 12", "trials = 40"))
    out = tmp_path / "out"
    driver = subprocess.Popen([*study_command(), str(study), "--out", str(out), "--workers", "2", "--batch", "2",
                               "--no-plots", "--quiet"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 300
    while _complete(out) < 8:
        assert driver.poll() is None, "the driver ended before it could be killed"
        assert time.monotonic() < deadline
        time.sleep(0.2)
    children = psutil.Process(driver.pid).children(recursive=True)
    os.kill(driver.pid, signal.SIGKILL)
    driver.wait()
    for c in children:  # the cluster's processes: their parent is gone
        try:
            c.kill()
        except psutil.NoSuchProcess:
            pass
    before = {t.number: (t.params, t.values) for t in stored_trials(out, "det") if t.state.name == "COMPLETE"}
    assert len(before) >= 8
    p = run_study(study, "--out", str(out), "--workers", "2", "--batch", "2", "--no-plots", "--quiet")
    assert p.returncode == 0, p.stderr
    after = stored_trials(out, "det")
    done = [t for t in after if t.state.name == "COMPLETE"]
    assert len(done) == 40
    # Nothing told before the kill was lost or changed.
    assert all(before[n] == (t.params, t.values) for t in done for n in [t.number] if n in before)
    assert set(before) <= {t.number for t in done}
    # Trials that were running lost only their place: failed as "interrupted", rerun with their parameters.
    interrupted = [t for t in after if t.state.name == "FAIL"]
    assert all(t.user_attrs.get("fail_reason") == "interrupted" for t in interrupted)
    done_params = [t.params for t in done]
    ran = [t for t in interrupted if len(t.params) == 2]  # (one killed while being asked has fewer)
    assert all(t.params in done_params for t in ran), ([(t.number, t.params) for t in interrupted], done_params)


def test_worker_dying_mid_trial_is_retried_once_then_failed(tmp_path: Path) -> None:
    study = write_study(tmp_path / "det.toml", STUDY.replace("trials = 12", "trials = 8"))
    calm = tmp_path / "calm"
    run_study(study, "--out", str(calm), "--workers", "2", "--batch", "4", "--no-plots", "--quiet")
    out = tmp_path / "out"
    die = f"2:1:{tmp_path / 'count2'},5:2:{tmp_path / 'count5'}"
    p = run_study(study, "--out", str(out), "--workers", "2", "--batch", "4", "--no-plots",
                  env={"TUNESIM_STUDY_DIE_ON_TRIAL": die})
    assert p.returncode == 0, p.stderr
    trials = {t.number: t for t in stored_trials(out, "det")}
    calm_trials = {t.number: t for t in stored_trials(calm, "det")}
    # Trial 2's worker died once: it ran again and gave the undisturbed run's metrics.
    assert trials[2].state.name == "COMPLETE" and info(trials[2])["attempts"] == 2
    assert info(trials[2])["metrics"] == info(calm_trials[2])["metrics"]
    # Trial 5's worker died twice: failed, with the reason; the study went on to 8 counted trials.
    assert trials[5].state.name == "FAIL"
    assert "the worker died twice running it" in trials[5].user_attrs["fail_reason"]
    # Trial 4 shared trial 5's task (batch 4 over 2 workers: tasks of 2): it died with it once,
    # then ran in a task of its own and completed, as undisturbed.
    assert trials[4].state.name == "COMPLETE" and info(trials[4])["attempts"] == 2
    assert info(trials[4])["metrics"] == info(calm_trials[4])["metrics"]
    assert sum(t.state.name in ("COMPLETE", "FAIL") for t in trials.values()) == 8
    assert (tmp_path / "count5").stat().st_size == 2
