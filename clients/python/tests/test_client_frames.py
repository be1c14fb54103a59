"""Frame retries against a responder in the test (on real LCM) that behaves as the daemon's
renderer does when it is slow or a frame is damaged in transit: the client asks again at once
after a CRC mismatch, and a resend that finds the render queue full does not fail the frame
whose earlier copy is still queued."""

from __future__ import annotations

import io
import os
import sys
import threading
import time
import zlib

import lcm
import numpy as np
import pytest
from PIL import Image

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # the helper beside, whatever pytest's import mode
import _client_daemon as support  # noqa: E402
from _client_daemon import write_key
from tunesim._auth import AuthCounter, MessageAuth, load_key_file
from tunesim._messages import frame_request_t, frame_t, lcm_url_for_port
from tunesim.client import Client, RequestError


def png_of(rgb: np.ndarray) -> bytes:
    out = io.BytesIO()
    Image.fromarray(rgb, "RGB").save(out, "PNG")
    return out.getvalue()


class Renderer:
    """Answers the n-th FRAME_REQUEST copy (1-based) as script(n) says: None (silence), "busy",
    "corrupt" or "ok"; a 32x16 picture, signed with the client's key."""

    def __init__(self, url: str, instance: str, key: bytes, script):
        self.lc = lcm.LCM(url)
        self.instance = instance
        self.auth, self.counter = MessageAuth(key), AuthCounter()
        self.script = script
        self.requests = 0
        self.image = np.zeros((16, 32, 3), dtype=np.uint8)
        self.image[:, :, 2] = 200
        self.image[4, 7] = (255, 0, 0)
        self._stop = False
        self.lc.subscribe(f"TUNESIM/{instance}/FRAME_REQUEST", self._on_request)
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _on_request(self, channel: str, data: bytes) -> None:
        r = frame_request_t.decode(data)
        self.requests += 1
        what = self.script(self.requests)
        if what is None:
            return
        f = frame_t()
        f.client_id, f.request_id, f.tick = r.client_id, r.request_id, 42
        f.width, f.height, f.format = 32, 16, frame_request_t.FORMAT_PNG
        if what == "busy":
            f.ok, f.error = False, "frame queue full (4 of 4 requests pending); retry later"
            f.data, f.size = b"", 0
        else:
            f.ok = True
            png = png_of(self.image)
            f.crc32 = zlib.crc32(png)
            if what == "corrupt":  # a flipped byte on the way
                png = png[:40] + bytes([png[40] ^ 1]) + png[41:]
            f.data, f.size = png, len(png)
        self.lc.publish(f"TUNESIM/{self.instance}/FRAME", self.auth.sign(f.encode(), self.counter.next()))

    def _run(self) -> None:
        while not self._stop:
            self.lc.handle_timeout(50)

    def close(self) -> None:
        self._stop = True
        self._thread.join()


@pytest.fixture
def endpoint(tmp_path):
    key_file = str(write_key(tmp_path / "key"))
    instance = f"frames-{os.getpid()}-{time.monotonic_ns()}"
    return lcm_url_for_port(support.session_port() + 5), instance, key_file, load_key_file(key_file)


def test_a_corrupt_frame_is_requested_again_at_once(endpoint):
    url, instance, key_file, key = endpoint
    renderer = Renderer(url, instance, key, lambda n: "corrupt" if n == 1 else "ok")
    try:
        with Client(url, instance, key_file=key_file) as c:
            t0 = time.monotonic()
            f = c.frame(32, 16, timeout_s=10)
            took = time.monotonic() - t0
    finally:
        renderer.close()
    assert (f.crc_failures, f.attempts, renderer.requests) == (1, 2, 2)
    assert took < 0.9  # at once, not after the 1 s resend interval
    assert f.image.shape == (16, 32, 3) and np.array_equal(f.image, renderer.image)


def test_a_resend_that_finds_the_queue_full_waits_for_the_queued_copy(endpoint):
    url, instance, key_file, key = endpoint
    # The first copy is rendered late (answered when the third arrives); the second finds the
    # queue full.
    renderer = Renderer(url, instance, key, lambda n: {1: None, 2: "busy", 3: "ok"}.get(n, None))
    try:
        with Client(url, instance, key_file=key_file) as c:
            f = c.frame(32, 16, timeout_s=10)
    finally:
        renderer.close()
    assert f.attempts == 3 and np.array_equal(f.image, renderer.image)


def test_the_first_copy_refused_as_busy_is_an_error_naming_why(endpoint):
    url, instance, key_file, key = endpoint
    renderer = Renderer(url, instance, key, lambda n: "busy")
    try:
        with Client(url, instance, key_file=key_file) as c:
            with pytest.raises(RequestError, match="frame queue full"):
                c.frame(32, 16, timeout_s=10)
    finally:
        renderer.close()
    assert renderer.requests == 1
