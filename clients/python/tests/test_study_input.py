"""tunesim-study on bad input: each mistake gets exit status 2 and one message naming the field,
the value and what is allowed; nothing is written to an existing study's storage."""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from _study import run_study, stored_trials, write_study

GOOD = """
name = "t"
manoeuvres = ["settle"]
trials = 4
seed = 1
batch = 2
[parameters]
"suspension.damping_factor" = { low = 0.2, high = 0.9 }
[[objectives]]
metric = "settle.settle_time_s"
"""


def _load_error(tmp_path: Path, text: str) -> str:
    """The study reader's message, in-process (the CLI prints exactly this)."""
    from tunesim.study import StudyError, load

    with pytest.raises(StudyError) as e:
        load(write_study(tmp_path / "s.toml", text))
    return str(e.value)


def _error(tmp_path: Path, text: str, *args: str) -> str:
    """tunesim-study as a process: exit status 2, the message on stderr, no traceback."""
    study = write_study(tmp_path / "s.toml", text)
    p = run_study(study, "--out", str(tmp_path / "out"), *args, check=False, timeout_s=120)
    assert p.returncode == 2, f"exit {p.returncode}\n{p.stdout}\n{p.stderr}"
    assert "Traceback" not in p.stderr, p.stderr
    return p.stderr


def test_unknown_parameter_names_it_and_the_known_ones(tmp_path: Path) -> None:
    err = _error(tmp_path, GOOD.replace("suspension.damping_factor", "suspension.damping"))
    assert "'suspension.damping' is not a designer parameter" in err
    assert "suspension.damping_factor" in err  # the list of known keys


def test_range_outside_the_table_names_the_allowed_range(tmp_path: Path) -> None:
    err = _load_error(tmp_path, GOOD.replace("high = 0.9", "high = 1.5"))
    assert "parameters.suspension.damping_factor.high = 1.5 is outside the parameter's allowed range [0, 1]" in err


def test_empty_range(tmp_path: Path) -> None:
    err = _load_error(tmp_path, GOOD.replace("low = 0.2, high = 0.9", "low = 0.6, high = 0.6"))
    assert "suspension.damping_factor: empty range [0.6, 0.6]" in err


def test_unknown_metric_lists_what_the_manoeuvre_reports(tmp_path: Path) -> None:
    err = _load_error(tmp_path, GOOD.replace("settle.settle_time_s", "settle.lap_time_s"))
    assert "unknown metric 'settle.lap_time_s'" in err
    assert "sit_height_error_m" in err


def test_metric_of_a_manoeuvre_not_in_the_study(tmp_path: Path) -> None:
    err = _load_error(tmp_path, GOOD.replace("settle.settle_time_s", "bump.settle_time_s"))
    assert "'bump' is not one of the study's manoeuvres (settle)" in err


def test_unknown_sampler_and_bad_constraint(tmp_path: Path) -> None:
    assert "sampler = 'annealing' is not allowed: must be one of tpe, nsga2, cmaes, random, grid" in \
        _load_error(tmp_path, 'sampler = "annealing"\n' + GOOD)
    assert "constraints[0] = 'settle.overshoot_m < 1' is not a constraint" in \
        _load_error(tmp_path, 'constraints = ["settle.overshoot_m < 1"]\n' + GOOD)


def test_bad_option_value(tmp_path: Path) -> None:
    assert "--batch = 0 is not allowed: must be in [1, 1024]" in _error(tmp_path, GOOD, "--batch", "0")


def test_unreachable_scheduler_is_a_clear_error_within_the_timeout(tmp_path: Path) -> None:
    start = time.monotonic()
    err = _error(tmp_path, GOOD, "--scheduler", "tcp://127.0.0.1:9")
    assert "--scheduler tcp://127.0.0.1:9: cannot reach the Dask scheduler" in err
    assert time.monotonic() - start < 60


def test_changed_study_is_refused_and_storage_kept(tmp_path: Path) -> None:
    study = write_study(tmp_path / "s.toml", GOOD)
    out = tmp_path / "out"
    assert run_study(study, "--out", str(out), "--workers", "1", "--no-plots").returncode == 0
    before = [(t.number, t.state.name, t.params) for t in stored_trials(out, "t")]
    assert len(before) == 4
    err = _error(tmp_path, GOOD.replace("high = 0.9", "high = 0.8"), "--workers", "1")
    assert "holds study 't' with another search space" in err
    assert [(t.number, t.state.name, t.params) for t in stored_trials(out, "t")] == before
