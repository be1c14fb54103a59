"""evaluate / evaluate_many against tunesim-eval: the same runner and metrics, so the numbers
must be bit-identical (tunesim-eval --json prints shortest round-trip doubles, NaN as null)."""

from __future__ import annotations

import csv
import io
import json
import math

import numpy as np
import pytest

import tunesim

from conftest import REPO, run_tool

DEFAULT = str(REPO / "data" / "tunings" / "default.toml")
SOFT = str(REPO / "data" / "tunings" / "soft.toml")


def eval_json(manoeuvre: str, *args: str) -> dict:
    r = run_tool("tunesim-eval", manoeuvre, *args, "--json")
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


def same_metrics(python: dict, cli: dict) -> None:
    assert list(python) == list(cli), "metric names or order differ"
    for name, value in cli.items():
        got = python[name]
        if value is None:
            assert math.isnan(got), f"{name}: {got} but tunesim-eval has null"
        else:
            assert got == value, f"{name}: {got!r} != tunesim-eval {value!r}"


@pytest.mark.parametrize("manoeuvre", ["bump", "settle", "braking"])
def test_metrics_equal_tunesim_eval(manoeuvre):
    cli = eval_json(manoeuvre, "--tuning", DEFAULT)
    py = tunesim.evaluate(manoeuvre, DEFAULT)
    assert py["manoeuvre"] == cli["manoeuvre"]
    same_metrics(py["metrics"], cli["metrics"])


def test_overrides_equal_tunesim_eval_set():
    cli = eval_json("bump", "--tuning", SOFT, "--set", "suspension.damping_factor=0.65", "--set", "tyre.radius_m=0.33")
    by_kwargs = tunesim.evaluate("bump", SOFT, suspension__damping_factor=0.65, tyre__radius_m=0.33)
    same_metrics(by_kwargs["metrics"], cli["metrics"])
    # A dict on top of the defaults is the same tuning as the file plus the same keys only when the
    # file holds the defaults: default.toml + overrides == dict of overrides.
    cli_default = eval_json("bump", "--tuning", DEFAULT, "--set", "suspension.damping_factor=0.65")
    by_dict = tunesim.evaluate("bump", {"suspension": {"damping_factor": 0.65}})
    same_metrics(by_dict["metrics"], cli_default["metrics"])
    by_text = tunesim.evaluate("bump", ["suspension.damping_factor=0.65"])
    same_metrics(by_text["metrics"], cli_default["metrics"])


def test_a_retune_changes_the_metrics():
    # Guards the comparisons above against a binding that ignores the tuning.
    a = tunesim.evaluate("bump")["metrics"]["max_compression_fraction"]
    b = tunesim.evaluate("bump", suspension__damping_factor=0.2)["metrics"]["max_compression_fraction"]
    assert a != b


def test_telemetry_equals_the_csv(tmp_path):
    out = tmp_path / "bump.csv"
    r = run_tool("tunesim-eval", "bump", "--tuning", DEFAULT, "--telemetry", str(out), "--rate", "50", "--json")
    assert r.returncode == 0, r.stderr
    rows = list(csv.DictReader(io.StringIO(out.read_text())))
    tel = tunesim.evaluate("bump", DEFAULT, telemetry_rate_hz=50)["telemetry"]
    assert len(rows) == len(tel["t_s"]) > 200  # 5 s at 50 Hz
    wheels = ["fl", "fr", "rl", "rr"]
    # The CSV prints 9 significant digits: a relative error up to 5e-9.
    close = dict(rtol=1e-8, atol=1e-12)
    assert np.allclose(tel["t_s"], [float(r["t_s"]) for r in rows], **close)
    assert np.allclose(tel["speed_m_per_s"], [float(r["speed_m_per_s"]) for r in rows], **close)
    assert np.allclose(tel["height_m"], [float(r["height_m"]) for r in rows], **close)
    assert tel["normal_force_n"].shape == (len(rows), 4)
    for w, name in enumerate(wheels):
        assert np.allclose(tel["suspension_length_m"][:, w], [float(r[f"suspension_length_{name}_m"]) for r in rows], **close)
        assert np.allclose(tel["normal_force_n"][:, w], [float(r[f"normal_force_{name}_n"]) for r in rows], rtol=1e-8, atol=1e-6)
        assert (tel["in_contact"][:, w] == np.array([r[f"in_contact_{name}"] == "1" for r in rows])).all()
    # The bump lifts the wheels off: the arrays are not trivially constant.
    assert not tel["in_contact"].all()


def test_evaluate_many_equals_single_runs_whatever_the_threads():
    pairs = [("bump", None), ("settle", {"suspension.damping_factor": 0.4}), ("bump", SOFT), ("settle", None)]
    single = [tunesim.evaluate(m, t)["metrics"] for m, t in pairs]
    for threads in (1, 2):
        batch = tunesim.evaluate_many(pairs, threads=threads)
        assert [r["metrics"] for r in batch] == single


def test_evaluate_many_errors():
    pairs = [("bump", None), ("bump", {"suspension.damping_factor": 7})]
    with pytest.raises(ValueError, match=r"pair 1: .*suspension\.damping_factor = 7"):
        tunesim.evaluate_many(pairs)
    results = tunesim.evaluate_many(pairs, errors="return")
    assert "metrics" in results[0] and "suspension.damping_factor = 7" in results[1]["error"]


def test_bad_key_and_value_name_key_value_and_range():
    p = tunesim.parameter("suspension.damping_factor")
    with pytest.raises(ValueError) as e:
        tunesim.evaluate("bump", suspension__damping_factor=7)
    assert f"suspension.damping_factor = 7 is not allowed: must be in {p['range']}" in str(e.value)
    with pytest.raises(ValueError, match=r"unknown tuning parameter 'suspension\.dampingfactor'; known: .*suspension\.damping_factor"):
        tunesim.evaluate("bump", {"suspension.dampingfactor": 0.5})
    with pytest.raises(ValueError, match=r"body\.car_mass_kg = 'heavy' is not a number; allowed \[300, 5000\] kg"):
        tunesim.evaluate("bump", ["body.car_mass_kg=heavy"])


def test_the_same_error_text_as_tunesim_eval():
    r = run_tool("tunesim-eval", "bump", "--set", "tyre.radius_m=5")
    assert r.returncode == 2
    cli_message = r.stderr.strip().removeprefix("error: --set tyre.radius_m=5: ")
    with pytest.raises(ValueError) as e:
        tunesim.evaluate("bump", tyre__radius_m=5)
    assert cli_message in str(e.value)


def test_bad_manoeuvre_and_rate():
    with pytest.raises(ValueError, match="nosuch"):
        tunesim.evaluate("nosuch")
    with pytest.raises(ValueError, match=r"telemetry_rate_hz = 0 is not allowed"):
        tunesim.evaluate("bump", telemetry_rate_hz=0)


def test_file_errors_name_the_file_once():
    with pytest.raises(ValueError) as e:
        tunesim.Sim("gym", "nosuch.toml")
    assert str(e.value).count("nosuch.toml") == 1 and "cannot open" in str(e.value)
    with pytest.raises(ValueError, match=r"^.*soft\.toml: suspension\.damping_factor = 2 is not allowed"):
        tunesim.evaluate("bump", SOFT, suspension__damping_factor=2)
