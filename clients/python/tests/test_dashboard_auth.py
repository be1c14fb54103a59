"""tunesim-dashboard's authentication without a browser: the exposed mode's token comes from
the daemon's key file, and options that would expose an unprotected page are refused."""

from __future__ import annotations

import hashlib
import hmac
import json
import os
import subprocess
import sys
import urllib.error
import urllib.request

import pytest

import _client_daemon as support
from _dashboard_support import Dashboard, wait_ready


def run_dashboard(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "tunesim.dashboard.app", *args], capture_output=True, text=True,
                          timeout=120, cwd=support.REPO)


def test_print_token_is_the_hmac_of_the_key_file(tmp_path):
    key_file = support.write_key(tmp_path / "key")
    key = bytes.fromhex(key_file.read_text().strip())
    # Worked by hand: HMAC-SHA256 keyed by the 32 key bytes over the fixed context string.
    want = hmac.new(key, b"tunesim-dashboard-token", hashlib.sha256).hexdigest()
    r = run_dashboard("--print-token", "--key-file", str(key_file))
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == want


def test_print_token_refuses_a_group_readable_key(tmp_path):
    key_file = support.write_key(tmp_path / "key")
    key_file.chmod(0o640)
    r = run_dashboard("--print-token", "--key-file", str(key_file))
    assert r.returncode == 2
    assert "chmod 600" in r.stderr


@pytest.mark.parametrize("args, text", [
    (("--host", "0.0.0.0", "--insecure"), "--host = 0.0.0.0 exposes the page"),
    (("--host", "0.0.0.0", "--token", "abc"), "--token is for loopback only"),
    (("--port", "0"), "--port = 0 out of range [1, 65535]"),
    (("--max-fps", "61"), "--max-fps = 61.0 out of range [0, 60]"),
    (("--frame-size", "10x10"), "--frame-size = '10x10'"),
])
def test_bad_options_are_refused_naming_the_option(args, text):
    r = run_dashboard(*args)
    assert r.returncode == 2
    assert text in r.stderr


def test_exposed_dashboard_uses_the_key_token_and_says_what_it_exposes(tmp_path):
    d = support.Daemon(tmp_path, f"dash-exp-{os.getpid()}", support.session_port() + 13)
    dash = None
    try:
        wait_ready(d)
        dash = Dashboard(d, tmp_path, ("--host", "0.0.0.0", "--max-fps", "0"))
        key = bytes.fromhex(d.key_file.read_text().strip())
        token = hmac.new(key, b"tunesim-dashboard-token", hashlib.sha256).hexdigest()
        assert dash.token == token
        assert "EXPOSED on 0.0.0.0" in dash.log_text()
        with urllib.request.urlopen(f"{dash.base}/api/config?token={token}", timeout=30) as r:
            cfg = json.loads(r.read())
        assert cfg["instance"] == d.instance
        with pytest.raises(urllib.error.HTTPError) as e:
            urllib.request.urlopen(f"{dash.base}/api/config?token={token[:-1]}x", timeout=30)
        assert e.value.code == 403
    finally:
        if dash:
            dash.stop()
        d.stop()
