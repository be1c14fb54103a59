"""The tuning report's plot (RK4 stability region, quarter-car modes, step response), drawn by
``tunesim-tune FILE --plot OUT.png`` when the tunesim-tune found supports it. The dashboard does
not draw it itself: one plot, one implementation."""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from pathlib import Path
from typing import Optional


PLOT_FILE_NAME = "tuning_in_force.toml"


def find_tool(path: Optional[str]) -> Optional[str]:
    """``path`` or tunesim-tune on PATH, if its --help offers --plot; else None."""
    tool = path or shutil.which("tunesim-tune")
    if not tool:
        return None
    try:
        out = subprocess.run([tool, "--help"], capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.TimeoutExpired):
        return None
    return tool if "--plot" in out.stdout + out.stderr else None


def render(tool: str, designer_toml: str, timeout_s: float = 120.0) -> bytes:
    """PNG bytes of ``tunesim-tune`` on the tuning in force; RuntimeError with its message."""
    with tempfile.TemporaryDirectory(prefix="tunesim-dashboard-") as d:
        # Run in the folder with a relative name: the plot's title names the file as given, so
        # it reads "tuning_in_force.toml", not a random temporary path.
        tuning, png = Path(d) / PLOT_FILE_NAME, Path(d) / "plot.png"
        tuning.write_text(designer_toml)
        r = subprocess.run([tool, PLOT_FILE_NAME, "--plot", str(png)], cwd=d, capture_output=True, text=True,
                           timeout=timeout_s)
        if r.returncode != 0 or not png.is_file():
            raise RuntimeError(f"tunesim-tune --plot failed ({r.returncode}): {(r.stderr or r.stdout).strip()[-500:]}")
        return png.read_bytes()
