"""Test support for the dashboard tests: the real daemon, the real tunesim-dashboard process
(``python -m tunesim.dashboard.app``) on a free loopback port, and Debian's chromium driven by
Playwright (no browser download: ``executable_path``)."""

from __future__ import annotations

import os
import pathlib
import socket
import subprocess
import sys
import time

import _client_daemon as support

CHROMIUM = os.environ.get("TUNESIM_CHROMIUM", "/usr/bin/chromium")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Dashboard:
    """tunesim-dashboard as a child process; ``url`` carries the token it printed."""

    def __init__(self, daemon: support.Daemon, workdir: pathlib.Path, extra: tuple[str, ...] = ()):
        self.port = free_port()
        self.log_path = workdir / "dashboard.log"
        self._log = open(self.log_path, "w")
        args = [sys.executable, "-m", "tunesim.dashboard.app", "--lcm-url", daemon.url, "--instance",
                daemon.instance, "--key-file", str(daemon.key_file), "--port", str(self.port), *extra]
        self.process = subprocess.Popen(args, cwd=support.REPO, stdout=self._log, stderr=subprocess.STDOUT)
        self.base = f"http://127.0.0.1:{self.port}"
        self.url = self._wait_url()

    def _wait_url(self, timeout_s: float = 60.0) -> str:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if self.process.poll() is not None:
                raise RuntimeError(f"tunesim-dashboard exited with {self.process.returncode}:\n{self.log_text()}")
            for line in self.log_text().splitlines():
                if "open http" in line:
                    url = line.split("open ", 1)[1].strip()
                    try:
                        socket.create_connection(("127.0.0.1", self.port), 0.5).close()
                        return url
                    except OSError:
                        pass
            time.sleep(0.1)
        raise TimeoutError(f"tunesim-dashboard printed no URL within {timeout_s} s:\n{self.log_text()}")

    @property
    def token(self) -> str:
        return self.url.split("token=", 1)[1]

    def log_text(self) -> str:
        return self.log_path.read_text()

    def stop(self) -> None:
        support.stop_process(self.process)
        self._log.close()


def wait_ready(daemon: support.Daemon, timeout_s: float = 60.0) -> None:
    """Until the daemon answers STATUS; a loaded host may answer "server busy" meanwhile."""
    from tunesim.client import RequestError

    deadline = time.monotonic() + timeout_s
    with daemon.client() as c:
        while True:
            try:
                daemon.wait_ready(c, timeout_s)
                return
            except RequestError as e:
                if "busy" not in str(e) or time.monotonic() > deadline:
                    raise
                time.sleep(0.2)


def launch_chromium(playwright):
    args = ["--no-sandbox"] if os.geteuid() == 0 else []
    return playwright.chromium.launch(executable_path=CHROMIUM, headless=True, args=args)
