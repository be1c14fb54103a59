"""Shared fixtures: where the repository, its built tools and shipped data are. Tests that
compare with a C++ tool skip (with the reason) when the tool has not been built."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[3]
BUILD = Path(os.environ.get("TUNESIM_BUILD_DIR", REPO / "build"))
if not BUILD.is_absolute():
    BUILD = REPO / BUILD


def tool(name: str) -> Path:
    path = BUILD / "bin" / name
    if not path.is_file():
        pytest.skip(f"{path} is not built (cmake --build build --target {name})")
    return path


def run_tool(name: str, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([str(tool(name)), *args], cwd=REPO, capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="session")
def repo() -> Path:
    return REPO


@pytest.fixture(scope="session")
def build_dir() -> Path:
    return BUILD
