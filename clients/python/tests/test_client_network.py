"""The client hears only this host unless allow_remote: its LCM receive socket carries the same
source-address filter as the daemon's and the CLI's (sim_server/transport/lcm_source_filter.cpp).

The two-host test uses network namespaces joined by a veth pair (TEST-NET-1 addresses, which
nothing routes), created and removed by the test; it needs root and `ip`, as the C++
two-hosts test does.
"""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import sys

import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # the helper beside, whatever pytest's import mode
import _client_daemon as support  # noqa: E402
from _client_daemon import write_key
from tunesim import _source_filter
from tunesim._messages import lcm_url_for_port
from tunesim.client import Client

SO_GET_FILTER = 26


def filter_lengths(port: int) -> list[int]:
    """Instructions of the socket filter of each UDP socket of this process bound to port.

    Linux reads the buffer length of SO_GET_FILTER in instructions (8 bytes each) and answers
    with the count, so a 1024-byte buffer is safe for programs of at most 128 instructions."""
    out = []
    for name in os.listdir("/proc/self/fd"):
        try:
            s = socket.socket(fileno=os.dup(int(name)))
        except (ValueError, OSError):
            continue
        with s:
            if s.type == socket.SOCK_DGRAM and s.family == socket.AF_INET and s.getsockname()[1] == port:
                # Linux answers with the program and its length in instructions (0 = no filter).
                out.append(len(s.getsockopt(socket.SOL_SOCKET, SO_GET_FILTER, 1024)))
    return out


def test_receive_socket_is_filtered_unless_allow_remote(tmp_path):
    key = str(write_key(tmp_path / "key"))
    port = support.session_port() + 2
    expected = 5 + 1 + len(_source_filter.local_ipv4_addresses())
    if expected > 128:
        pytest.skip(f"this host has {expected - 6} addresses: its filter is too long to read back safely")
    with Client(lcm_url_for_port(port), "filtered", key_file=key):
        # load, one compare per address (0.0.0.0 and this host's), mask, compare 127/8, drop, accept
        assert filter_lengths(port) == [expected]
    with Client(lcm_url_for_port(port + 1), "open", key_file=key, allow_remote=True):
        assert filter_lengths(port + 1) == [0]


def test_a_url_that_reaches_the_network_needs_allow_remote(tmp_path):
    key = str(write_key(tmp_path / "key"))
    url = f"udpm://239.255.76.67:{support.session_port() + 3}?ttl=1"
    with pytest.raises(ValueError, match=r"ttl > 0 .* allow_remote=True"):
        Client(url, "x", key_file=key)
    with Client(url, "x", key_file=key, allow_remote=True) as c:
        assert c.lcm_url == url


def test_filter_program_accepts_only_local_sources():
    # By hand: insn 0 loads the source address; 1..2 compare 0.0.0.0 and 10.0.0.1, each jumping
    # to accept (insn 6); 3 masks the top byte, 4 jumps to accept on 127, 5 drops.
    assert _source_filter._program([0x0A000001]) == [
        (0x20, 0, 0, (-0x100000 + 12) & 0xFFFFFFFF),
        (0x15, 4, 0, 0),
        (0x15, 3, 0, 0x0A000001),
        (0x54, 0, 0, 0xFF000000),
        (0x15, 1, 0, 0x7F000000),
        (0x06, 0, 0, 0),
        (0x06, 0, 0, 0xFFFFFFFF),
    ]


RECEIVER = """
import sys, time
from tunesim.client import Client
url, instance, key, allow = sys.argv[1:5]
c = Client(url, instance, key_file=key, allow_remote=allow == "1")
print("ready", flush=True)
deadline = time.monotonic() + 6
while c.latest_state() is None and time.monotonic() < deadline:
    time.sleep(0.05)
s = c.latest_state()
print("tick", -1 if s is None else s.tick, flush=True)
"""

SENDER = """
import sys, time, lcm
from tunesim._auth import AuthCounter, MessageAuth, load_key_file
from tunesim._messages import state_t
url, instance, key, seconds = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4])
lc, auth, counter = lcm.LCM(url), MessageAuth(load_key_file(key)), AuthCounter()
end = time.monotonic() + seconds
tick = 0
while time.monotonic() < end:
    s = state_t()
    s.tick = tick = tick + 1
    s.orientation_wxyz = [1.0, 0.0, 0.0, 0.0]
    lc.publish(f"TUNESIM/{instance}/STATE", auth.sign(s.encode(), counter.next()))
    time.sleep(0.05)
"""


def sh(*args: str) -> None:
    subprocess.run(args, check=True, capture_output=True)


@pytest.fixture
def two_hosts():
    if os.geteuid() != 0 or shutil.which("ip") is None:
        pytest.skip("needs root and ip (network namespaces joined by a veth pair)")
    tag = str(os.getpid())
    here, there = f"tunesim-pyhere-{tag}", f"tunesim-pythere-{tag}"
    va, vb = f"tpy{tag[-8:]}a", f"tpy{tag[-8:]}b"
    made = []
    try:
        for ns in (here, there):
            sh("ip", "netns", "add", ns)
            made.append(ns)
        sh("ip", "link", "add", va, "type", "veth", "peer", "name", vb)
        sh("ip", "link", "set", va, "netns", here)
        sh("ip", "link", "set", vb, "netns", there)
        for ns, dev, addr in ((here, va, "192.0.2.11/24"), (there, vb, "192.0.2.12/24")):
            sh("ip", "-n", ns, "addr", "add", addr, "dev", dev)
            sh("ip", "-n", ns, "link", "set", "lo", "up")
            sh("ip", "-n", ns, "link", "set", dev, "up")
            sh("ip", "-n", ns, "route", "add", "224.0.0.0/4", "dev", dev)  # LCM's multicast group
        yield here, there
    finally:
        for ns in made:
            subprocess.run(["ip", "netns", "del", ns], capture_output=True)  # removes the veth pair too


def test_state_from_another_host_is_heard_only_with_allow_remote(two_hosts, tmp_path):
    here, there = two_hosts
    key = str(write_key(tmp_path / "key"))  # the same key on both hosts: only the source differs
    instance = f"remote-{os.getpid()}"
    url = lcm_url_for_port(support.session_port() + 4)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in sys.path if p))
    receivers = {allow: subprocess.Popen(["ip", "netns", "exec", here, sys.executable, "-c", RECEIVER, url, instance,
                                          key, allow], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                         env=env)
                 for allow in ("0", "1")}
    try:
        for p in receivers.values():
            assert p.stdout.readline().strip() == "ready", p.stderr.read()
        remote_url = url.replace("ttl=0", "ttl=1")
        subprocess.run(["ip", "netns", "exec", there, sys.executable, "-c", SENDER, remote_url, instance, key, "3"],
                       check=True, env=env, timeout=60)
        results = {allow: p.communicate(timeout=30)[0].split() for allow, p in receivers.items()}
    finally:
        for p in receivers.values():
            if p.poll() is None:
                p.kill()
    assert results["1"][0] == "tick" and int(results["1"][1]) > 0  # the datagrams did reach this host
    assert results["0"] == ["tick", "-1"]  # ... and the filter dropped them
