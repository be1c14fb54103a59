"""evaluate_variants: per-variant designer keys over one baseline tuning. Each variant must give
the bits tunesim-eval gives for the same baseline file plus `--set` (an independent path: the CLI
reads the file and applies the assignments itself), whatever the number of threads."""

from __future__ import annotations

import json
import math

import pytest

import tunesim

from conftest import REPO, run_tool

SOFT = str(REPO / "data" / "tunings" / "soft.toml")  # damping_factor = 0.35


def cli_metrics(manoeuvre: str, *sets: str) -> dict:
    args = [a for s in sets for a in ("--set", s)]
    r = run_tool("tunesim-eval", manoeuvre, "--tuning", SOFT, *args, "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    return {k: math.nan if v is None else v for k, v in out["metrics"].items()}


def same(a: dict, b: dict) -> bool:
    return list(a) == list(b) and all(x == y or (math.isnan(x) and math.isnan(y)) for x, y in zip(a.values(), b.values()))


def test_variants_over_a_baseline_equal_tunesim_eval_with_set() -> None:
    manoeuvres = ["settle", "bump"]
    variants = [None, {"suspension.damping_factor": 0.6}, {"suspension__damping_factor": 0.2,
                                                            "suspension.min_compression_ratio": 0.3}]
    results = tunesim.evaluate_variants(manoeuvres, variants, SOFT)
    assert [len(row) for row in results] == [2, 2, 2]
    sets = [(), ("suspension.damping_factor=0.6",), ("suspension.damping_factor=0.2", "suspension.min_compression_ratio=0.3")]
    for row, s in zip(results, sets):
        for m, r in zip(manoeuvres, row):
            assert r["manoeuvre"] == m
            assert same(r["metrics"], cli_metrics(m, *s)), (m, s)
    # The override replaced the baseline's damping: the bump responds differently from soft alone.
    assert results[1][1]["metrics"]["peak_vertical_accel_m_per_s2"] != results[0][1]["metrics"]["peak_vertical_accel_m_per_s2"]
    # Two threads: the same bits.
    again = tunesim.evaluate_variants(manoeuvres, variants, SOFT, threads=2)
    assert all(same(a["metrics"], b["metrics"]) for ra, rb in zip(results, again) for a, b in zip(ra, rb))


def test_variant_errors_name_the_variant_manoeuvre_key_and_range() -> None:
    variants = [{"suspension.damping_factor": 0.5}, {"suspension.damping_factor": 7}]
    with pytest.raises(ValueError, match=r"variant 1, manoeuvre settle: .*suspension\.damping_factor = 7 is not allowed"):
        tunesim.evaluate_variants(["settle"], variants)
    results = tunesim.evaluate_variants(["settle"], variants, errors="return")
    assert "metrics" in results[0][0] and "must be in [0, 1]" in results[1][0]["error"]
    assert tunesim.evaluate_variants(["settle"], []) == []
    with pytest.raises(ValueError, match=r"threads = 0 is not allowed"):
        tunesim.evaluate_variants(["settle"], [None], threads=0)
