"""Test support for the study tests: write a study file, run tunesim-study as a user would (a
separate process: it starts its own Dask cluster), read its trials back from the Optuna storage."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path
from typing import Any

STUDY_TIMEOUT_S = 600


def write_study(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


def study_command() -> list[str]:
    script = Path(sys.executable).parent / "tunesim-study"
    return [str(script)] if script.exists() else [sys.executable, "-m", "tunesim.study"]


def run_study(study: Path, *args: str, env: dict[str, str] | None = None, timeout_s: float = STUDY_TIMEOUT_S,
              check: bool = True, prefix: tuple[str, ...] = ()) -> subprocess.CompletedProcess:
    """Runs tunesim-study; `prefix` goes before the command (e.g. `ip netns exec NS`)."""
    full_env = dict(os.environ, **(env or {}))
    p = subprocess.run([*prefix, *study_command(), str(study), *args], capture_output=True, text=True, timeout=timeout_s,
                       env=full_env)
    if check and p.returncode not in (0, 1):
        raise AssertionError(f"tunesim-study exited {p.returncode}\nstdout:\n{p.stdout}\nstderr:\n{p.stderr[-4000:]}")
    return p


def stored_trials(out: Path, name: str) -> list[Any]:
    import optuna

    from tunesim.study.storage import open_storage

    study = optuna.load_study(study_name=name, storage=open_storage(out, writer=False))
    return sorted(study.get_trials(deepcopy=False), key=lambda t: t.number)


def info(trial: Any) -> dict[str, Any]:
    from tunesim.study.outputs import info as trial_info

    return trial_info(trial)


def outcome(trials: list[Any]) -> list[tuple[Any, ...]]:
    """What must not depend on workers or completion order: number, state, params, values, metrics."""
    return [(t.number, t.state.name, sorted(t.params.items()), t.values,
             sorted((k, repr(v)) for k, v in info(t)["metrics"].items())) for t in trials]
