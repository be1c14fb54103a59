"""The examples run and print what they promise."""

from __future__ import annotations

import subprocess
import sys

from conftest import REPO


def run_example(*args: str) -> str:
    r = subprocess.run([sys.executable, *args], cwd=REPO, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    return r.stdout


def test_sit_height():
    out = run_example("examples/sit_height.py", "--wheel-mass-kg", "18")
    lines = [l for l in out.splitlines() if l.strip().endswith("mm") and " kg " in l]
    assert len(lines) == 2, out
    assert lines[0].split()[0] == "10.0" and lines[1].split()[0] == "18.0"


def test_compare_bump(tmp_path):
    png = tmp_path / "bump.png"
    out = run_example("examples/compare_bump.py", "default", "soft", "--plot", str(png))
    assert "max_compression_fraction" in out
    row = next(l for l in out.splitlines() if l.startswith("max_compression_fraction")).split()
    assert float(row[1]) != float(row[2])  # soft and default differ on the bump
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
