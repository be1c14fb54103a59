"""Test support for the Client tests: the real tunesim-server as a child process.

Each test session gets its own instance name and LCM port, so concurrent test runs (or a
daemon a user left running) never see each other's traffic. The binaries come from
$TUNESIM_BIN (default <repo>/build/bin). Importing this module also makes ``tunesim.client``
importable from a source checkout: it adds clients/python/src to sys.path when the package is
not installed, and generates the lcm-gen types into a temporary directory
(``TUNESIM_LCM_TYPES``) when the package does not ship them.
"""

from __future__ import annotations

import atexit
import glob
import importlib.util
import os
import pathlib
import secrets
import shutil
import subprocess
import sys
import tempfile
import time

REPO = pathlib.Path(__file__).resolve().parents[3]
BIN = pathlib.Path(os.environ.get("TUNESIM_BIN", REPO / "build" / "bin"))


def _ensure_importable() -> None:
    if importlib.util.find_spec("tunesim") is None:
        sys.path.insert(0, str(REPO / "clients" / "python" / "src"))
    if importlib.util.find_spec("tunesim._lcm") is None and not os.environ.get("TUNESIM_LCM_TYPES"):
        out = tempfile.mkdtemp(prefix="tunesim-lcm-types-")
        atexit.register(shutil.rmtree, out, True)
        subprocess.run(["lcm-gen", "--python", "--package-prefix", "tunesim._lcm", "--ppath", out,
                        *sorted(glob.glob(str(REPO / "msgs" / "*.lcm")))], check=True, stdout=subprocess.DEVNULL)
        os.environ["TUNESIM_LCM_TYPES"] = out


_ensure_importable()

from tunesim.client import Client, RequestError, RequestTimeout  # noqa: E402


def write_key(path: pathlib.Path) -> pathlib.Path:
    """A fresh 32-byte key as 64 hex digits, mode 0600 (what the daemon creates)."""
    path.write_text(secrets.token_hex(32) + "\n")
    path.chmod(0o600)
    return path


def session_port() -> int:
    # Away from the C++ integration tests' 7700 + index and from the default 7667.
    return 17000 + os.getpid() % 2000


def stop_process(process: subprocess.Popen, grace_s: float = 10.0) -> None:
    """SIGTERM, then SIGKILL if the process has not exited within grace_s."""
    if process.poll() is None:
        process.terminate()
        try:
            process.wait(grace_s)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()


class Daemon:
    """tunesim-server started paused on its own instance and port, with its own key and data dir."""

    def __init__(self, workdir: pathlib.Path, instance: str, port: int, extra: tuple[str, ...] = ()):
        from tunesim._messages import lcm_url_for_port

        server = BIN / "tunesim-server"
        if not server.exists():
            raise FileNotFoundError(f"{server} not found (TUNESIM_BIN = {BIN}): build the project first")
        self.instance = instance
        self.url = lcm_url_for_port(port)
        self.key_file = write_key(workdir / "key")
        self.log_path = workdir / "server.log"
        args = [str(server), "--lcm-url", self.url, "--instance", instance, "--key-file", str(self.key_file),
                "--data-dir", str(workdir / "data"), "--paused", *extra]
        self._log = open(self.log_path, "w")
        self.process = subprocess.Popen(args, cwd=REPO, stdout=self._log, stderr=subprocess.STDOUT)

    def client(self, **kw) -> Client:
        kw.setdefault("key_file", str(self.key_file))
        return Client(self.url, self.instance, **kw)

    def wait_ready(self, client: Client, timeout_s: float = 30.0) -> None:
        deadline = time.monotonic() + timeout_s
        while True:
            if self.process.poll() is not None:
                raise RuntimeError(f"tunesim-server exited with {self.process.returncode}; see {self.log_path}:\n"
                                   + self.log_path.read_text()[-2000:])
            try:
                client.status(timeout_s=1.0)
                return
            except RequestTimeout:
                if time.monotonic() > deadline:
                    raise
            except RequestError as e:
                # A request sent while the daemon was still starting waited in the socket longer
                # than the daemon's 100 ms bound, and it sheds it as busy: ask again.
                if "server busy" not in e.error or time.monotonic() > deadline:
                    raise
                time.sleep(0.05)

    def stop(self) -> None:
        stop_process(self.process)
        self._log.close()
