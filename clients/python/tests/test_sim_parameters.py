"""parameters(): the designer parameter table other tools build search spaces and sliders on."""

from __future__ import annotations

import math
import tomllib

import pytest

import tunesim

from conftest import REPO


def test_contains_every_key_of_the_default_tuning_file():
    with open(REPO / "data" / "tunings" / "default.toml", "rb") as f:
        doc = tomllib.load(f)
    file_keys = {f"{section}.{name}" for section, table in doc.items() for name in table}
    table_keys = [p["key"] for p in tunesim.parameters()]
    assert file_keys, "default.toml has no keys"
    assert file_keys <= set(table_keys), f"missing: {sorted(file_keys - set(table_keys))}"
    assert len(table_keys) == len(set(table_keys)), "a key appears twice"


def test_entries_are_complete_and_defaults_in_range():
    for p in tunesim.parameters():
        for field in ("key", "section", "name", "unit", "kind", "default", "min", "max", "max_exclusive", "range", "help"):
            assert field in p, f"{p.get('key')} lacks {field}"
        assert p["key"] == f"{p['section']}.{p['name']}"
        assert p["help"], f"{p['key']} has no help text"
        assert p["min"] <= p["max"], p["key"]
        values = p["default"] if p["kind"] == "array" else [p["default"]]
        if p["kind"] == "array":
            assert p["min_count"] <= len(values) <= p["max_count"], p["key"]
        for v in values:
            assert math.isfinite(v) and p["min"] <= v, p["key"]
            assert v < p["max"] if p["max_exclusive"] else v <= p["max"], p["key"]


def test_defaults_equal_the_shipped_default_tuning():
    # data/tunings/default.toml is written from the table (tuning_to_toml): same numbers.
    with open(REPO / "data" / "tunings" / "default.toml", "rb") as f:
        doc = tomllib.load(f)
    for p in tunesim.parameters():
        if p["name"] in doc.get(p["section"], {}):
            assert doc[p["section"]][p["name"]] == pytest.approx(p["default"], rel=0, abs=0), p["key"]


def test_parameter_lookup_and_unknown_key():
    assert tunesim.parameter("suspension.damping_factor")["unit"] == "1"
    with pytest.raises(KeyError, match="unknown tuning parameter 'suspension.nope'"):
        tunesim.parameter("suspension.nope")
