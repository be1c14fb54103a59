"""tunesim-study on an existing Dask cluster of two hosts: network namespaces `host1` (the
scheduler and a worker, 192.0.2.1) and `host2` (a worker, 192.0.2.2), joined by a bridge in a
third namespace where the study driver runs (192.0.2.100). Addresses of TEST-NET-1, as
tests/integration/cli/two_hosts_test.cpp uses, and every one of them inside namespaces the test
creates: the machine's own network is never on the path (a machine may itself use TEST-NET-1).
Created and removed by the test (`ip netns`, needs root). The trials run on workers of both hosts, each recorded per trial, and
the results equal the embedded cluster's with the same seed and --batch."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from _study import info, outcome, run_study, stored_trials, write_study
from test_study_determinism import STUDY

SCHEDULER = "tcp://192.0.2.1:8786"
START_TIMEOUT_S = 60


def _sh(*args: str) -> None:
    subprocess.run(args, check=True, capture_output=True, timeout=30)


class TwoHosts:
    def __init__(self, tag: str, logs: Path):
        self.ns = [f"tsstudy{tag}a", f"tsstudy{tag}b"]
        self.driver = f"tsstudy{tag}d"  # the driver's namespace, which holds the bridge
        self.bridge = f"tsbr{tag}"
        self.logs = logs
        self.processes: list[subprocess.Popen] = []

    def __enter__(self) -> "TwoHosts":
        try:
            d = self.driver
            _sh("ip", "netns", "add", d)
            _sh("ip", "-n", d, "link", "set", "lo", "up")
            _sh("ip", "-n", d, "link", "add", self.bridge, "type", "bridge")
            _sh("ip", "-n", d, "addr", "add", "192.0.2.100/24", "dev", self.bridge)
            _sh("ip", "-n", d, "link", "set", self.bridge, "up")
            for i, ns in enumerate(self.ns):
                host, peer = f"{ns}h", f"{ns}p"
                _sh("ip", "netns", "add", ns)
                _sh("ip", "link", "add", host, "type", "veth", "peer", "name", peer)
                _sh("ip", "link", "set", host, "netns", ns)
                _sh("ip", "link", "set", peer, "netns", d)
                _sh("ip", "-n", d, "link", "set", peer, "master", self.bridge)
                _sh("ip", "-n", d, "link", "set", peer, "up")
                _sh("ip", "-n", ns, "addr", "add", f"192.0.2.{i + 1}/24", "dev", host)
                _sh("ip", "-n", ns, "link", "set", "lo", "up")
                _sh("ip", "-n", ns, "link", "set", host, "up")
        except BaseException:
            self.__exit__()
            raise
        return self

    def start(self, ns: str, *args: str, name: str) -> None:
        log = open(self.logs / f"{name}.log", "w")
        self.processes.append(subprocess.Popen(["ip", "netns", "exec", ns, *args], stdout=log,
                                               stderr=subprocess.STDOUT, start_new_session=True))

    def __exit__(self, *exc: object) -> None:
        for p in self.processes:
            if p.poll() is None:
                p.terminate()
        for p in self.processes:
            try:
                p.wait(15)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        for ns in (*self.ns, self.driver):  # each takes its veth ends (and the bridge) along
            subprocess.run(["ip", "netns", "del", ns], capture_output=True, timeout=30)


WAIT_FOR_WORKERS = """
import sys, time
from distributed import Client
n, scheduler, deadline = int(sys.argv[1]), sys.argv[2], time.monotonic() + float(sys.argv[3])
while True:
    try:
        with Client(scheduler, timeout=5) as c:
            c.wait_for_workers(n, timeout=max(1.0, deadline - time.monotonic()))
            sys.exit(0)
    except (OSError, TimeoutError):
        if time.monotonic() > deadline:
            raise
"""


def _wait_for_workers(driver_ns: str, n: int) -> None:
    # From the driver's namespace: the scheduler's address is reachable only there.
    subprocess.run(["ip", "netns", "exec", driver_ns, sys.executable, "-c", WAIT_FOR_WORKERS, str(n), SCHEDULER,
                    str(START_TIMEOUT_S)], check=True, timeout=START_TIMEOUT_S + 30)


@pytest.mark.skipif(os.geteuid() != 0, reason="needs root to create network namespaces (ip netns add)")
@pytest.mark.skipif(shutil.which("ip") is None, reason="needs iproute2 (ip)")
def test_trials_run_on_both_hosts_and_equal_the_embedded_run(tmp_path: Path) -> None:
    study = write_study(tmp_path / "det.toml", STUDY)
    embedded = tmp_path / "embedded"
    assert run_study(study, "--out", str(embedded), "--workers", "2", "--batch", "4", "--no-plots",
                     "--quiet").returncode == 0
    dask = str(Path(sys.executable).parent / "dask")
    with TwoHosts(str(os.getpid() % 100000), tmp_path) as hosts:
        a, b = hosts.ns
        hosts.start(a, dask, "scheduler", "--host", "192.0.2.1", "--port", "8786", "--no-dashboard", name="scheduler")
        for ns, address in ((a, "192.0.2.1"), (b, "192.0.2.2")):
            hosts.start(ns, dask, "worker", SCHEDULER, "--host", address, "--nthreads", "1", "--nworkers", "1",
                        "--no-dashboard", name=f"worker-{address}")
        _wait_for_workers(hosts.driver, 2)
        remote = tmp_path / "remote"
        p = run_study(study, "--out", str(remote), "--scheduler", SCHEDULER, "--batch", "4", "--no-plots",
                      timeout_s=300, prefix=("ip", "netns", "exec", hosts.driver))
        assert p.returncode == 0, p.stderr
    trials = stored_trials(remote, "det")
    hosts_used = {info(t)["worker"].rsplit(":", 1)[0] for t in trials}
    assert hosts_used == {"tcp://192.0.2.1", "tcp://192.0.2.2"}
    assert outcome(trials) == outcome(stored_trials(embedded, "det"))
