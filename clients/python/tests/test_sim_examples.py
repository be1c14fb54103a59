"""The examples run and print what they promise."""

from __future__ import annotations

import subprocess
import sys

import pytest

import tunesim

from conftest import REPO


def run_example(*args: str) -> str:
    r = subprocess.run([sys.executable, *args], cwd=REPO, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    return r.stdout


def test_sit_height():
    out = run_example("clients/python/examples/sit_height.py", "--wheel-mass-kg", "18")
    rows = [l.split() for l in out.splitlines() if " kg " in l]
    assert [r[0] for r in rows] == ["10.0", "18.0"], out
    heights_mm = [float(r[2]) for r in rows]
    # The springs carry the body (their rest point does not depend on the wheels); each tyre
    # carries its wheel too, so 8 kg more per wheel sinks the car by 8 g / k_tyre
    # = 8 * 9.81 / 200000 N/m = 0.392 mm.
    k_tyre = tunesim.parameter("tyre.contact_stiffness_n_per_m")["default"]
    expected_mm = 8 * 9.81 / k_tyre * 1000
    assert heights_mm[0] - heights_mm[1] == pytest.approx(expected_mm, rel=0.1)
    assert [float(r[4]) for r in rows] == [300.0, 300.0]  # strut length = grounded_length_m


def test_compare_bump(tmp_path):
    png = tmp_path / "bump.png"
    out = run_example("clients/python/examples/compare_bump.py", "default", "soft", "--plot", str(png))
    assert "max_compression_fraction" in out
    row = next(l for l in out.splitlines() if l.startswith("max_compression_fraction")).split()
    assert float(row[1]) != float(row[2])  # soft and default differ on the bump
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
