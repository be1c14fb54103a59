"""Shared fixtures: where the repository, its built tools and shipped data are. Tests that
compare with a C++ tool skip (with the reason) when the tool has not been built."""

from __future__ import annotations

import os
import subprocess
import sys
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


@pytest.fixture(scope="module")
def daemon(request, tmp_path_factory):
    """The real tunesim-server for one test module, started paused on its own instance, port, key
    and data directory, answering before the first test; stopped (SIGTERM, then SIGKILL) after the
    module. A module varies it with DAEMON_NAME (instance prefix), DAEMON_PORT_OFFSET (added to
    the session's port) and DAEMON_EXTRA (more server arguments)."""
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import _client_daemon as support

    name = getattr(request.module, "DAEMON_NAME", "pytest")
    d = support.Daemon(tmp_path_factory.mktemp(name), f"{name}-{os.getpid()}",
                       support.session_port() + getattr(request.module, "DAEMON_PORT_OFFSET", 0),
                       extra=tuple(getattr(request.module, "DAEMON_EXTRA", ())))
    try:
        with d.client() as c:
            d.wait_ready(c)
        yield d
    finally:
        d.stop()
