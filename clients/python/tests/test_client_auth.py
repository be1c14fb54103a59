"""Client authentication: key files as the daemon checks them, tags, counters, and a forged
server (a responder in this test, on real LCM, signing with another key or not at all)."""

from __future__ import annotations

import hashlib
import hmac
import os
import sys
import threading
import time

import lcm
import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # the helper beside, whatever pytest's import mode
import _client_daemon as support  # noqa: E402
from _client_daemon import write_key
from tunesim import _auth
from tunesim._auth import AuthCheck, AuthCounter, KeyFileError, MessageAuth, default_key_path, load_key_file
from tunesim._messages import input_t, lcm_url_for_port, reply_t, request_t, state_t
from tunesim.client import AuthenticationError, Client, RequestTimeout


def test_stdlib_hmac_is_hmac_sha256():
    # RFC 4231 test case 2, as tests/unit/transport/auth_test.cpp pins it for OpenSSL.
    tag = hmac.new(b"Jefe", b"what do ya want for nothing?", hashlib.sha256).hexdigest()
    assert tag == "5bdcc146bf60754e6a042426089575c75a003f089d2739839dec58b964ec3843"


def sample_input() -> bytes:
    m = input_t()
    m.client_id = "unit"
    m.seq = 42
    m.value_mask = input_t.THROTTLE
    m.throttle = 0.5
    return m.encode()


def test_tag_is_the_hmac_of_the_bytes_with_the_tag_zeroed_and_the_counter_covered():
    key = bytes(range(32))
    signed = MessageAuth(key).sign(sample_input(), 1234567)
    decoded = input_t.decode(signed)  # still one valid input_t
    assert decoded.auth_counter == 1234567 and decoded.throttle == 0.5
    expected = hmac.new(key, signed[:-32] + bytes(32), hashlib.sha256).digest()
    assert signed[-32:] == expected
    assert MessageAuth(key).verify(signed) is AuthCheck.OK
    assert _auth.trailer_counter(signed) == 1234567


def test_any_changed_byte_another_key_or_no_tag_fails():
    key = bytes(range(32))
    signed = MessageAuth(key).sign(sample_input(), 99)
    auth = MessageAuth(key)
    for i in range(len(signed)):  # the counter and the tag included
        changed = bytearray(signed)
        changed[i] ^= 0x01
        assert auth.verify(bytes(changed)) is not AuthCheck.OK, f"byte {i}"
    assert MessageAuth(bytes(32 * [7])).verify(signed) is AuthCheck.BAD_TAG
    assert auth.verify(sample_input()) is AuthCheck.MISSING_TAG
    assert auth.verify(b"short") is AuthCheck.MISSING_TAG


def test_counters_strictly_increase_across_threads_and_follow_the_clock():
    counter = AuthCounter()
    per_thread: list[list[int]] = [[] for _ in range(4)]

    def run(out: list[int]) -> None:
        for _ in range(5000):
            out.append(counter.next())

    threads = [threading.Thread(target=run, args=(out,)) for out in per_thread]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    everything = [c for out in per_thread for c in out]
    assert len(set(everything)) == len(everything)
    for out in per_thread:
        assert all(a < b for a, b in zip(out, out[1:]))
    # The daemon accepts counters within 30 s of its CLOCK_REALTIME.
    assert abs(counter.next() - time.clock_gettime_ns(time.CLOCK_REALTIME)) < 1_000_000_000


def test_key_file_checks_match_the_daemons(tmp_path):
    good = write_key(tmp_path / "key")
    assert len(load_key_file(str(good))) == 32
    good.chmod(0o644)
    with pytest.raises(KeyFileError, match=r"has mode 0644.*chmod 600"):
        load_key_file(str(good))
    good.chmod(0o600)
    link = tmp_path / "link"
    link.symlink_to(good)
    with pytest.raises(KeyFileError, match="symbolic link"):
        load_key_file(str(link))
    junk = tmp_path / "junk"
    junk.write_text("not hex\n")
    junk.chmod(0o600)
    with pytest.raises(KeyFileError, match="expected 64 hex digits.*got 7 characters"):
        load_key_file(str(junk))
    with pytest.raises(KeyFileError, match="no key file at .*missing.*tunesim-server creates it"):
        load_key_file(str(tmp_path / "missing"))
    with pytest.raises(KeyFileError, match="not a regular file"):
        load_key_file(str(tmp_path))
    with pytest.raises(KeyFileError, match="no key file"):
        Client(lcm_url_for_port(support.session_port() + 1), "k", key_file=str(tmp_path / "missing"))


def test_default_key_path_follows_xdg_then_home(monkeypatch):
    monkeypatch.setenv("XDG_CONFIG_HOME", "/x/config")
    monkeypatch.setenv("HOME", "/home/someone")
    assert default_key_path() == "/x/config/tunesim/key"
    monkeypatch.setenv("XDG_CONFIG_HOME", "relative")  # ignored, as by the daemon
    assert default_key_path() == "/home/someone/.config/tunesim/key"
    monkeypatch.delenv("XDG_CONFIG_HOME")
    assert default_key_path() == "/home/someone/.config/tunesim/key"


class Forger:
    """Answers every REQUEST of an instance that has no daemon, and publishes STATE, signing
    with the key it is given (None: untagged)."""

    def __init__(self, url: str, instance: str, key: bytes | None):
        self.lc = lcm.LCM(url)
        self.instance = instance
        self.auth = MessageAuth(key) if key else None
        self.counter = AuthCounter()
        self.requests_seen = 0
        self._stop = False
        self.lc.subscribe(f"TUNESIM/{instance}/REQUEST", self._on_request)
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _sign(self, data: bytes) -> bytes:
        return self.auth.sign(data, self.counter.next()) if self.auth else data

    def _on_request(self, channel: str, data: bytes) -> None:
        r = request_t.decode(data)
        self.requests_seen += 1
        rep = reply_t()
        rep.client_id, rep.request_id, rep.kind = r.client_id, r.request_id, r.kind
        rep.ok = True
        rep.payload_json = '{"instance": "forged", "tick": 123}'
        self.lc.publish(f"TUNESIM/{self.instance}/REPLY", self._sign(rep.encode()))

    def publish_state(self, tick: int) -> None:
        s = state_t()
        s.tick = tick
        s.orientation_wxyz = [1.0, 0.0, 0.0, 0.0]
        self.lc.publish(f"TUNESIM/{self.instance}/STATE", self._sign(s.encode()))

    def _run(self) -> None:
        while not self._stop:
            self.lc.handle_timeout(50)

    def close(self) -> None:
        self._stop = True
        self._thread.join()


@pytest.fixture
def forge(tmp_path):
    """(url, instance, our key file, our key, another key) on a port and instance of their own."""
    key_file = write_key(tmp_path / "key")
    instance = f"forge-{os.getpid()}-{time.monotonic_ns()}"
    return (lcm_url_for_port(support.session_port() + 1), instance, str(key_file), load_key_file(str(key_file)),
            bytes.fromhex("ab" * 32))


@pytest.mark.parametrize("forger_key", ["other", "none"])
def test_a_forged_reply_is_refused_with_a_clear_error(forge, forger_key):
    url, instance, key_file, _, other = forge
    forger = Forger(url, instance, other if forger_key == "other" else None)
    try:
        with Client(url, instance, key_file=key_file) as c:
            with pytest.raises(AuthenticationError) as e:
                c.status(timeout_s=0.6)
            reason = "auth.bad_tag" if forger_key == "other" else "auth.missing_tag"
            assert c.refused_messages[f"TUNESIM/{instance}/REPLY {reason}"] >= 1
    finally:
        forger.close()
    assert forger.requests_seen >= 1
    msg = str(e.value)
    assert f"reply on TUNESIM/{instance}/REPLY has no valid authentication tag" in msg
    assert key_file in msg and "no reply to status" in msg


def test_the_same_responder_with_the_right_key_is_believed(forge):
    # The control for the test above: only the key made the difference.
    url, instance, key_file, key, _ = forge
    forger = Forger(url, instance, key)
    try:
        with Client(url, instance, key_file=key_file) as c:
            assert c.status(timeout_s=2)["instance"] == "forged"
            forger.publish_state(77)
            assert c.wait_tick(77, timeout_s=2).tick == 77
    finally:
        forger.close()


def test_a_forged_state_is_refused(forge):
    url, instance, key_file, _, other = forge
    forger = Forger(url, instance, other)
    try:
        with Client(url, instance, key_file=key_file) as c:
            time.sleep(0.1)
            for tick in range(5):
                forger.publish_state(tick)
            with pytest.raises(RequestTimeout) as e:
                c.wait_state(timeout_s=0.5)
            assert c.latest_state() is None
            assert c.refused_messages[f"TUNESIM/{instance}/STATE auth.bad_tag"] >= 1
    finally:
        forger.close()
    assert f"STATE on TUNESIM/{instance}/STATE has no valid authentication tag" in str(e.value)


def test_insecure_client_sends_untagged_and_accepts_untagged(forge):
    url, instance, _, _, _ = forge
    forger = Forger(url, instance, None)
    seen: list[bytes] = []
    spy = lcm.LCM(url)
    spy.subscribe(f"TUNESIM/{instance}/REQUEST", lambda ch, data: seen.append(data))
    try:
        with Client(url, instance, insecure=True) as c:
            c.status(timeout_s=2)
            deadline = time.monotonic() + 2
            while not seen and time.monotonic() < deadline:
                spy.handle_timeout(50)
    finally:
        forger.close()
    assert seen and seen[0][-32:] == bytes(32)


def test_arguments_out_of_range_are_refused_before_anything_is_sent(forge):
    url, instance, key_file, _, _ = forge
    with pytest.raises(ValueError, match=r"client_id = 'x+' is 65 chars, allowed \[1, 64\]"):
        Client(url, instance, key_file=key_file, client_id="x" * 65)
    seen: list[bytes] = []
    spy = lcm.LCM(url)
    spy.subscribe(f"TUNESIM/{instance}/REQUEST", lambda ch, data: seen.append(data))
    with Client(url, instance, key_file=key_file) as c:
        with pytest.raises(ValueError, match=r"text is 1048577 bytes, allowed \[0, 1048576\]"):
            c.tune_set_toml("#" * (1048576 + 1))
        with pytest.raises(ValueError, match=r"factor = 200 out of range \[0.01, 100\]"):
            c.set_run_mode("factor", 200)
        with pytest.raises(ValueError, match=r"steer = -1.5 out of range \[-1, 1\]"):
            c.send_input(steer=-1.5)
        with pytest.raises(ValueError, match=r"camera = 'side' is not one of chase, orbit, top, free"):
            c.frame(camera="side")
    spy.handle_timeout(200)
    assert seen == []
