"""``tunesim.Client``: a running ``tunesim-server`` over LCM, from Python.

The same protocol as the ``tunesim`` CLI (clients/cli/client.cpp): channels
``TUNESIM/<instance>/<NAME>``, requests resent with the same ``(client_id, request_id)`` until
their reply arrives (the server answers repeats from its cache, so a retry never applies a
request twice), inputs resent with the same ``seq`` until acknowledged, frames checked by size
and CRC-32 end to end and requested again when lost or corrupt. Every message sent carries an
HMAC-SHA256 tag keyed by the daemon's key file (``default_key_path()``, or ``key_file=``) with
a strictly increasing counter; every reply, acknowledgement, frame, STATE, STATUS, TUNING and
EVENTS message is verified and refused without a valid tag.

Transport: LCM only (UDP multicast, the lcm PyPI package). Cyclone DDS (the daemon's
``--transport dds``) is not supported by this client; use the CLI for a DDS daemon. As the
daemon and the CLI do, the client receives only datagrams from this host (a socket filter on
LCM's receive socket, _source_filter.py) unless ``allow_remote=True``, which a URL with
``ttl`` > 0 (one that reaches the network) needs.

Threads: one background thread receives; every method may be called from any thread.
Callbacks registered with :meth:`Client.on_state` run on that thread and should return quickly.

Example::

    with tunesim.Client() as c:
        c.pause()
        c.step(100)
        print(c.latest_state().position_m)
        img = c.frame(width=320, height=180).image   # (180, 320, 3) uint8
"""

from __future__ import annotations

import collections
import itertools
import json
import logging
import os
import threading
import time
import zlib
from typing import Any, Callable, Iterable, Mapping, Optional, Sequence

import lcm

from . import _auth, _source_filter
from . import _messages as m
from ._args import (FACTOR_RANGE, MAX_CLIENT_ID_CHARS, RUN_MODES, STEP_COUNT_RANGE, build_frame_request,
                    build_input, check_int, check_range, check_text, decode_frame_image, tuning_values_text)
from ._auth import AuthCheck, KeyFileError, default_key_path, load_key_file
from ._results import Ack, AuthenticationError, Frame, Reply, RequestError, RequestTimeout, TunesimError
from ._state import State, Wheels, message_to_dict
from ._stream import StateStream, Subscription

__all__ = [
    "Ack", "AuthenticationError", "Client", "Frame", "KeyFileError", "Reply", "RequestError",
    "RequestTimeout", "State", "StateStream", "Subscription", "TunesimError", "Wheels",
    "default_key_path",
]

_log = logging.getLogger("tunesim.client")

# Messages LCM keeps per channel for the receive thread: 10 s of STATE at 1 kHz; few frames
# (up to 8 MB each), which come one per request.
_SUBSCRIPTION_QUEUE = 10000
_FRAME_QUEUE = 32

# Every Client of this process stamps counters from one clock: strictly increasing even when
# two clients share a client_id.
_COUNTER = _auth.AuthCounter()
_client_numbers = itertools.count()


class Client:
    """A connection to one tunesim-server instance over LCM (see the module docstring).

    Arguments:
        lcm_url: LCM URL; default the daemon's host-local
            ``udpm://239.255.76.67:7667?ttl=0&recv_buf_size=...``.
        instance: server instance (``--instance``), channels ``TUNESIM/<instance>/...``.
        key_file: the daemon's key file; default ``default_key_path()``
            (``$XDG_CONFIG_HOME/tunesim/key`` or ``~/.config/tunesim/key``).
        insecure: send untagged and accept untagged answers (a daemon run with ``--insecure``).
        client_id: 1..64 characters, unique per client; default ``tunesim-py-<pid>-<n>``.
        timeout_s: default wait for a reply, acknowledgement, frame or STATE, (0, 3600].
        retry_interval_s: first resend of an unanswered message; doubles up to 1 s (frames: at
            least 1 s, doubling up to 4 s, as rendering takes a while).
        allow_remote: also accept datagrams from other hosts (needed with a ``ttl`` > 0 URL).

    Raises :class:`KeyFileError` when the key file is missing or unsafe, ``ValueError`` for an
    argument out of range, ``OSError`` when LCM cannot open the URL.
    """

    def __init__(self, lcm_url: Optional[str] = None, instance: str = m.DEFAULT_INSTANCE, *,
                 key_file: Optional[str] = None, insecure: bool = False, client_id: Optional[str] = None,
                 timeout_s: float = 5.0, retry_interval_s: float = 0.1, allow_remote: bool = False):
        check_range("timeout_s", timeout_s, 1e-9, 3600, " s")
        check_range("retry_interval_s", retry_interval_s, 0.001, 60, " s")
        if not instance or "/" in instance:
            raise ValueError(f"instance = {instance!r} must be non-empty and contain no '/'")
        if client_id is None:
            client_id = f"tunesim-py-{os.getpid()}-{next(_client_numbers)}"
        if not 1 <= len(client_id) <= MAX_CLIENT_ID_CHARS:
            raise ValueError(f"client_id = {client_id!r} is {len(client_id)} chars, allowed [1, {MAX_CLIENT_ID_CHARS}]")
        self.instance = instance
        self.client_id = client_id
        self.timeout_s = float(timeout_s)
        self.retry_interval_s = float(retry_interval_s)
        self.insecure = insecure
        self.key_file = None if insecure else (key_file or default_key_path())
        self._auth = None if insecure else _auth.MessageAuth(load_key_file(self.key_file))
        self.lcm_url = lcm_url or m.default_lcm_url()
        if not allow_remote and _source_filter.udpm_url_leaves_host(self.lcm_url):
            raise ValueError(f"lcm_url = '{self.lcm_url}' has ttl > 0 (it sends to the network) but only "
                             "datagrams from this host are accepted: pass allow_remote=True to use it across "
                             "hosts, or use ttl=0")

        self._cond = threading.Condition()
        self._publish_lock = threading.Lock()
        self._closed = False
        # Answers are kept only for ids still awaited (late duplicates of a retry are dropped).
        self._pending_requests: set[int] = set()
        self._pending_inputs: set[int] = set()
        self._pending_frames: set[int] = set()
        self._replies: dict[int, Any] = {}
        self._acks: dict[int, Any] = {}
        self._frames: dict[int, Any] = {}
        self._bad_frames: dict[int, int] = collections.defaultdict(int)
        self._frame_refusals: dict[int, Any] = {}  # frames with ok = false, by request id
        self._refused_answers = 0  # replies / acks / frames for this client_id with a bad tag
        self._auth_error = ""
        self.refused_messages: dict[str, int] = collections.Counter()  # by "CHANNEL auth.reason"
        self._state_msg = None
        self._state_obj: Optional[State] = None
        self._states_received = 0
        self._callbacks: dict[str, list[Subscription]] = {"STATE": [], "STATUS": [], "TUNING": [], "EVENTS": []}
        self._streams: list[StateStream] = []
        self._status = None
        self._status_count = 0
        self._tuning = None
        self._events: collections.deque = collections.deque(maxlen=100000)
        # Request ids and seqs start from the wall clock in microseconds, as the CLI's: a later
        # process reusing a client id never collides with the server's reply cache or seq history.
        self._next_request_id = time.time_ns() // 1000
        self._next_seq = self._next_request_id

        try:
            self._lc = lcm.LCM(self.lcm_url)
        except Exception as e:  # the binding raises RuntimeError / IOError on a bad URL or socket
            raise OSError(f"lcm-url = '{self.lcm_url}': LCM cannot open it: {e}") from None
        port = _source_filter.udpm_url_port(self.lcm_url)
        if not allow_remote and port >= 0:
            self._lc.fileno()  # the udpm provider opens its receive socket on first use: now
            err = _source_filter.restrict_to_local_sources(port)
            if err:
                raise OSError(f"lcm: cannot restrict '{self.lcm_url}' to datagrams from this host ({err}); "
                              "pass allow_remote=True to accept other hosts")
        handlers = {"REPLY": self._on_reply, "INPUT_ACK": self._on_ack, "STATE": self._on_state,
                    "STATUS": self._on_status, "TUNING": self._on_tuning, "EVENTS": self._on_events,
                    "FRAME": self._on_frame}
        self._subs = []
        for name, handler in handlers.items():
            sub = self._lc.subscribe(m.lcm_channel_regex(self.channel(name)), self._guarded(handler))
            sub.set_queue_capacity(_FRAME_QUEUE if name == "FRAME" else _SUBSCRIPTION_QUEUE)
            self._subs.append(sub)
        self._thread = threading.Thread(target=self._receive_loop, name=f"tunesim-client-{client_id}",
                                        daemon=True)
        self._thread.start()

    # ------------------------------------------------------------------ lifetime

    def close(self) -> None:
        """Stops the receive thread and leaves the bus; idempotent."""
        with self._cond:
            if self._closed:
                return
            self._closed = True
            self._cond.notify_all()
        if threading.current_thread() is not self._thread:
            self._thread.join()
        for sub in self._subs:
            self._lc.unsubscribe(sub)
        self._subs = []

    def __enter__(self) -> "Client":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def channel(self, name: str) -> str:
        """``TUNESIM/<instance>/<name>``."""
        return m.channel(self.instance, name)

    # ------------------------------------------------------------------ receiving

    def _receive_loop(self) -> None:
        while not self._closed:
            try:
                self._lc.handle_timeout(50)
            except Exception as e:  # a socket error: report once a second, keep going
                _log.warning("tunesim client: LCM receive failed: %s", e)
                time.sleep(1.0)

    def _guarded(self, handler):
        def run(channel: str, data: bytes) -> None:
            try:
                handler(channel, data)
            except Exception:  # never let one message stop the receive thread
                _log.exception("tunesim client: handling a message on %s failed", channel)
        return run

    def _decode(self, cls, data: bytes):
        try:
            return cls.decode(data)
        except Exception:  # undecodable bytes: not ours, or damaged in transit
            return None

    def _authentic(self, channel: str, data: bytes, what: str, answer: bool = False) -> bool:
        if self._auth is None:
            return True
        check = self._auth.verify(data)
        if check is AuthCheck.OK:
            return True
        with self._cond:
            self.refused_messages[f"{channel} {check.value}"] += 1
            self._auth_error = (f"{what} on {channel} has no valid authentication tag: is the server using "
                                f"another key file? (key_file = '{self.key_file}')")
            if answer:
                self._refused_answers += 1
            self._cond.notify_all()
        return False

    def _on_reply(self, channel: str, data: bytes) -> None:
        r = self._decode(m.reply_t, data)
        if r is None or r.client_id != self.client_id or not self._authentic(channel, data, "reply", True):
            return
        with self._cond:
            if r.request_id in self._pending_requests:
                self._replies[r.request_id] = r
                self._cond.notify_all()

    def _on_ack(self, channel: str, data: bytes) -> None:
        a = self._decode(m.input_ack_t, data)
        if a is None or a.client_id != self.client_id:
            return
        if not self._authentic(channel, data, "input acknowledgement", True):
            return
        with self._cond:
            if a.seq not in self._pending_inputs:
                return
            # A resend of an input already applied is rejected as a repeat: never let that
            # rejection replace the original acknowledgement.
            old = self._acks.get(a.seq)
            if old is not None and old.ok:
                return
            self._acks[a.seq] = a
            self._cond.notify_all()

    def _on_state(self, channel: str, data: bytes) -> None:
        s = self._decode(m.state_t, data)
        if s is None or not self._authentic(channel, data, "STATE"):
            return
        with self._cond:
            self._state_msg = s
            self._state_obj = None
            self._states_received += 1
            for stream in self._streams:
                stream._push(s)
            callbacks = list(self._callbacks["STATE"])
            self._cond.notify_all()
        if callbacks:
            state = State(s)
            with self._cond:
                if self._state_msg is s:
                    self._state_obj = state
            self._run_callbacks(callbacks, state)

    def _run_callbacks(self, callbacks: list[Subscription], value: Any) -> None:
        for sub in callbacks:
            try:
                sub.callback(value)
            except Exception:  # a subscriber's bug must not stop the receive thread
                _log.exception("tunesim client: %s callback %r failed", sub.channel, sub.callback)

    def _deliver(self, channel: str, msg) -> None:
        with self._cond:
            callbacks = list(self._callbacks[channel])
        if callbacks:
            self._run_callbacks(callbacks, message_to_dict(msg))

    def _on_status(self, channel: str, data: bytes) -> None:
        s = self._decode(m.status_t, data)
        if s is None or not self._authentic(channel, data, "STATUS"):
            return
        with self._cond:
            self._status = s
            self._status_count += 1
            self._cond.notify_all()
        self._deliver("STATUS", s)

    def _on_tuning(self, channel: str, data: bytes) -> None:
        t = self._decode(m.tuning_t, data)
        if t is None or not self._authentic(channel, data, "TUNING"):
            return
        with self._cond:
            self._tuning = t
            self._cond.notify_all()
        self._deliver("TUNING", t)

    def _on_events(self, channel: str, data: bytes) -> None:
        e = self._decode(m.events_t, data)
        if e is None or not self._authentic(channel, data, "EVENTS"):
            return
        with self._cond:
            self._events.append(e)
            self._cond.notify_all()
        self._deliver("EVENTS", e)

    def _on_frame(self, channel: str, data: bytes) -> None:
        f = self._decode(m.frame_t, data)
        if f is None or f.client_id != self.client_id or not self._authentic(channel, data, "frame", True):
            return
        with self._cond:
            if f.request_id not in self._pending_frames:
                return
            # End to end: a frame whose bytes do not match its size and crc32 is re-requested.
            if not f.ok:
                self._frame_refusals[f.request_id] = f
            elif f.size != len(f.data) or (zlib.crc32(f.data) & 0xFFFFFFFF) != f.crc32:
                self._bad_frames[f.request_id] += 1
            else:
                self._frames[f.request_id] = f
            self._cond.notify_all()

    # ------------------------------------------------------------------ sending

    def _publish(self, channel: str, encoded: bytes) -> None:
        with self._publish_lock:
            self._publish_locked(channel, encoded)

    def _publish_locked(self, channel: str, encoded: bytes) -> None:
        # Each send, resends included, gets a fresh counter (the daemon refuses a repeated one),
        # and counters leave in order: signing and sending happen under _publish_lock.
        data = encoded if self._auth is None else self._auth.sign(encoded, _COUNTER.next())
        self._lc.publish(channel, data)

    def _check_open(self) -> None:
        if self._closed:
            raise TunesimError("client is closed")

    def _timeout_text(self, what: str) -> str:  # lock held
        if self.insecure:
            return what + " (insecure: nothing is signed, and a server that checks authentication ignores it)"
        if not self._auth_error:
            return what
        return f"{self._auth_error}; {what} (every answer was refused)"

    def _send_until(self, channel: str, encoded: bytes, timeout_s: float, interval_s: float,
                    max_interval_s: float, answered: Callable[[int], bool],
                    resend_now: Optional[Callable[[], bool]] = None, sent: bool = False) -> tuple[bool, int]:
        """Publishes (unless ``sent``: the first copy is already out), then waits until answered(sends),
        resending after interval_s (doubling up to max_interval_s), or at once when resend_now(),
        until timeout_s; returns (answered, attempts). Called with the condition held; releases
        it while publishing."""
        deadline = time.monotonic() + timeout_s
        attempts = 0
        while True:
            if not sent:
                self._cond.release()
                try:
                    self._publish(channel, encoded)
                finally:
                    self._cond.acquire()
            sent = False
            attempts += 1
            resend_at = min(deadline, time.monotonic() + interval_s)
            at_once = False
            while True:
                if answered(attempts):
                    return True, attempts
                if self._closed:
                    raise TunesimError("client is closed")
                if resend_now is not None and resend_now():
                    at_once = True
                    break
                left = resend_at - time.monotonic()
                if left <= 0:
                    break
                self._cond.wait(left)
            if not at_once:
                if time.monotonic() >= deadline:
                    return False, attempts
                interval_s = min(max_interval_s, interval_s * 2)

    def _endpoint_text(self) -> str:
        return f"lcm {self.lcm_url} instance '{self.instance}'"

    # ------------------------------------------------------------------ requests

    def request(self, kind: int, *, count: int = 0, mode: int = 0, factor: float = 1.0, tick: int = 0,
                from_tick: int = -1, to_tick: int = -1, text: str = "", overwrite: bool = False,
                timeout_s: Optional[float] = None, request_id: Optional[int] = None) -> Reply:
        """Sends one REQUEST (``kind``: a ``request_t`` constant) and waits for its REPLY.

        Resent with the same request id until answered; the reply is returned even when
        ``ok`` is false. Raises :class:`RequestTimeout` (naming the request, the wait and the
        endpoint) or :class:`AuthenticationError` when only refused answers arrived.
        ``request_id``: reuse an earlier request's id only to retry that same request (the
        server answers it from its cache without applying it again); default a fresh one.
        """
        self._check_open()
        timeout_s = self.timeout_s if timeout_s is None else timeout_s
        check_range("timeout_s", timeout_s, 1e-9, 3600, " s")
        check_text("text", text)
        r = m.request_t()
        r.client_id = self.client_id
        r.kind = kind
        r.count = count
        r.mode = mode
        r.factor = factor
        r.tick = tick
        r.from_tick = from_tick
        r.to_tick = to_tick
        r.text = text
        r.overwrite = overwrite
        with self._cond:
            if request_id is None:
                request_id = self._next_request_id
                self._next_request_id += 1
            r.request_id = request_id
            encoded = r.encode()
            t0 = time.monotonic()
            refused_before = self._refused_answers
            self._pending_requests.add(r.request_id)
            try:
                ok, attempts = self._send_until(self.channel("REQUEST"), encoded, timeout_s, self.retry_interval_s,
                                                1.0, lambda _: r.request_id in self._replies)
                if not ok:
                    what = (f"timeout: no reply to {m.kind_name(kind)} (request {r.request_id}) within "
                            f"{timeout_s:g} s after {attempts} attempts on {self._endpoint_text()}; "
                            "is tunesim-server running?")
                    if self._refused_answers > refused_before:
                        raise AuthenticationError(f"{self._auth_error}; {what} (every reply was refused)")
                    raise RequestTimeout(self._timeout_text(what))
                rep = self._replies.pop(r.request_id)
            finally:
                self._pending_requests.discard(r.request_id)
                self._replies.pop(r.request_id, None)
        try:
            payload = json.loads(rep.payload_json)
        except ValueError:
            payload = None
        return Reply(ok=rep.ok, kind=rep.kind, error=rep.error, tick=rep.tick, payload=payload,
                     payload_text=rep.payload_json, request_id=r.request_id, attempts=attempts,
                     latency_ms=(time.monotonic() - t0) * 1000.0)

    def _call(self, kind: int, timeout_s: Optional[float] = None, **fields) -> Reply:
        rep = self.request(kind, timeout_s=timeout_s, **fields)
        if not rep.ok:
            raise RequestError(m.kind_name(kind), rep.error, rep)
        return rep

    def status(self, timeout_s: Optional[float] = None) -> dict:
        """GET_STATUS: the fields of status_t as a dict (msgs/README.md)."""
        return self._call(m.request_t.GET_STATUS, timeout_s).payload

    def pause(self, timeout_s: Optional[float] = None) -> Reply:
        return self._call(m.request_t.PAUSE, timeout_s)

    def play(self, timeout_s: Optional[float] = None) -> Reply:
        return self._call(m.request_t.PLAY, timeout_s)

    def step(self, count: int = 1, timeout_s: Optional[float] = None) -> Reply:
        """STEP exactly ``count`` ticks, [1, 1000000] (pauses first if playing). The reply comes
        once they are done: ``payload`` {"from_tick", "to_tick", "count"}, ``tick`` after them."""
        count = check_int("count", count, *STEP_COUNT_RANGE)
        return self._call(m.request_t.STEP, timeout_s, count=count)

    def set_run_mode(self, mode: str, factor: float = 1.0, timeout_s: Optional[float] = None) -> Reply:
        """``mode``: realtime, factor (``factor`` sim s per wall s, [0.01, 100]) or max."""
        if mode not in RUN_MODES:
            raise ValueError(f"mode = {mode!r} is not one of realtime, factor, max")
        if mode == "factor":
            check_range("factor", factor, *FACTOR_RANGE)
        return self._call(m.request_t.SET_RUN_MODE, timeout_s, mode=RUN_MODES[mode], factor=float(factor))

    def reset_car(self, timeout_s: Optional[float] = None) -> Reply:
        return self._call(m.request_t.RESET_CAR, timeout_s)

    def tune_get(self, timeout_s: Optional[float] = None) -> dict:
        """GET_TUNING: {"revision", "designer_toml", "derived", ...}."""
        return self._call(m.request_t.GET_TUNING, timeout_s).payload

    def tune_set(self, values: Optional[Mapping[str, Any]] = None, timeout_s: Optional[float] = None,
                 **kw: Any) -> dict:
        """SET_TUNING_VALUES: designer keys, e.g. ``tune_set({"suspension.damping_factor": 0.7})``
        or nested ``tune_set({"suspension": {"damping_factor": 0.7}})``; keyword arguments are
        section-less keys. Returns {"revision", "applied_tick", "warnings"}; an unknown key or a
        value out of range raises :class:`RequestError` naming the key and its range."""
        return self._call(m.request_t.SET_TUNING_VALUES, timeout_s,
                          text=tuning_values_text(dict(values or {}, **kw))).payload

    def tune_set_toml(self, toml_text: str, timeout_s: Optional[float] = None) -> dict:
        """SET_TUNING: a whole designer tuning document (data/tunings format)."""
        return self._call(m.request_t.SET_TUNING, timeout_s, text=toml_text).payload

    def tune_set_file(self, path: str, timeout_s: Optional[float] = None) -> dict:
        """SET_TUNING with the text of a local tuning file."""
        with open(path, encoding="utf-8") as f:
            return self.tune_set_toml(f.read(), timeout_s)

    def history(self, timeout_s: Optional[float] = None) -> dict:
        return self._call(m.request_t.HISTORY, timeout_s).payload

    def snapshot(self, timeout_s: Optional[float] = None) -> dict:
        return self._call(m.request_t.SNAPSHOT, timeout_s).payload

    def revert(self, tick: int, timeout_s: Optional[float] = None) -> Reply:
        """REVERT to the snapshot at or before ``tick`` (>= 0)."""
        check_range("tick", tick, 0, 2**63 - 1)
        return self._call(m.request_t.REVERT, timeout_s, tick=int(tick))

    def replay(self, from_tick: int = -1, to_tick: int = -1, timeout_s: Optional[float] = None) -> Reply:
        """REPLAY history from ``from_tick`` (-1: current) to ``to_tick`` (-1: end), to > from."""
        check_range("from_tick", from_tick, -1, 2**63 - 1)
        check_range("to_tick", to_tick, -1, 2**63 - 1)
        if to_tick != -1 and from_tick >= 0 and to_tick <= from_tick:
            raise ValueError(f"to_tick = {to_tick} out of range (from_tick = {from_tick}, end of history] (or -1)")
        return self._call(m.request_t.REPLAY, timeout_s, from_tick=int(from_tick), to_tick=int(to_tick))

    def takeover(self, timeout_s: Optional[float] = None) -> Reply:
        return self._call(m.request_t.TAKEOVER, timeout_s)

    def clear_history(self, timeout_s: Optional[float] = None) -> Reply:
        return self._call(m.request_t.CLEAR_HISTORY, timeout_s)

    def save(self, name: str, overwrite: bool = False, timeout_s: Optional[float] = None) -> dict:
        """SAVE the history as ``name`` inside the daemon's data directory (a plain name)."""
        return self._call(m.request_t.SAVE, timeout_s, text=name, overwrite=overwrite).payload

    def load(self, name: str, timeout_s: Optional[float] = None) -> dict:
        """LOAD ``name`` from the daemon's data directory."""
        return self._call(m.request_t.LOAD, timeout_s, text=name).payload

    def run_manoeuvre(self, name: str, timeout_s: Optional[float] = None) -> dict:
        """RUN_MANOEUVRE ``name`` (data/manoeuvres/NAME.toml) for the tuning in force, on a copy of
        the daemon's world: {"manoeuvre", "track", "tuning_tick", "simulated_s", "metrics"}."""
        return self._call(m.request_t.RUN_MANOEUVRE, timeout_s or max(self.timeout_s, 60.0), text=name).payload

    # ------------------------------------------------------------------ inputs

    def send_input(self, throttle: Optional[float] = None, brake: Optional[float] = None,
                   steer: Optional[float] = None, handbrake: Optional[float] = None,
                   events: Iterable[str | int] = (), *, wait_ack: bool = True, validate: bool = True,
                   timeout_s: Optional[float] = None) -> Ack:
        """Sends one INPUT: the values given are held until changed; ``events`` (reset_car,
        shift_up, shift_down, toggle_auto_gearbox, or their codes) apply once on the next tick.

        With ``wait_ack`` the input is resent with the same seq until acknowledged. Values are
        checked here first (``ValueError`` naming field, value and range) unless ``validate`` is
        false; the server's refusal raises :class:`RequestError`.
        """
        self._check_open()
        timeout_s = self.timeout_s if timeout_s is None else timeout_s
        msg = build_input(self.client_id, throttle, brake, steer, handbrake, events, validate)
        ch = self.channel("INPUT")
        t0 = time.monotonic()
        # The daemon refuses a seq not greater than the last it accepted: seqs are taken and sent
        # under one lock, so inputs from several threads leave in seq order.
        with self._publish_lock:
            with self._cond:
                msg.seq = self._next_seq
                self._next_seq += 1
                refused_before = self._refused_answers
                if wait_ack:
                    self._pending_inputs.add(msg.seq)
            encoded = msg.encode()
            try:
                self._publish_locked(ch, encoded)
            except BaseException:
                with self._cond:
                    self._pending_inputs.discard(msg.seq)
                raise
        if not wait_ack:
            return Ack(seq=msg.seq, applied_tick=None, attempts=1, latency_ms=0.0)
        with self._cond:
            try:
                ok, attempts = self._send_until(ch, encoded, timeout_s, self.retry_interval_s, 1.0,
                                                lambda _: msg.seq in self._acks, sent=True)
                if not ok:
                    what = (f"timeout: no acknowledgement of input seq {msg.seq} within {timeout_s:g} s after "
                            f"{attempts} attempts on {self._endpoint_text()}; is tunesim-server running?")
                    if self._refused_answers > refused_before:
                        raise AuthenticationError(f"{self._auth_error}; {what} (every acknowledgement was refused)")
                    raise RequestTimeout(self._timeout_text(what))
                a = self._acks[msg.seq]
                applied_tick = a.applied_tick
                if not a.ok and attempts > 1 and "repeat" in a.error:
                    # The first copy reached the server (its acknowledgement was lost or is on its
                    # way): the input was applied once. Give the original a moment to arrive.
                    self._cond.wait_for(lambda: self._acks[msg.seq].ok, 0.2)
                    a = self._acks[msg.seq]
                    applied_tick = a.applied_tick if a.ok else -1
                    if not a.ok:
                        a = None
            finally:
                self._pending_inputs.discard(msg.seq)
                self._acks.pop(msg.seq, None)
        if a is not None and not a.ok:
            raise RequestError("input", a.error, a)
        return Ack(seq=msg.seq, applied_tick=applied_tick, attempts=attempts,
                   latency_ms=(time.monotonic() - t0) * 1000.0)

    # ------------------------------------------------------------------ frames

    def frame(self, width: int = 640, height: int = 360, camera: str = "chase", *, orbit_angle_rad: float = 0.0,
              eye_m: Sequence[float] = (0.0, 0.0, 10.0), target_m: Sequence[float] = (0.0, 0.0, 0.0),
              hud: bool = True, legend: bool = False, distance_m: float = 0.0, height_m: float = 0.0,
              format: str = "png", timeout_s: Optional[float] = None) -> Frame:
        """Renders one frame on the daemon and returns it as an (height, width, 3) uint8 array.

        ``camera``: chase, orbit (``orbit_angle_rad``), top, or free (``eye_m`` looking at
        ``target_m``, world frame). ``distance_m`` / ``height_m``: 0 = the camera's default.
        ``format``: png (decoded with Pillow; ``Frame.png`` keeps the file bytes) or rgba (raw).
        Lost or corrupt frames (size / CRC-32 mismatch) are requested again.
        """
        self._check_open()
        timeout_s = self.timeout_s if timeout_s is None else timeout_s
        req = build_frame_request(self.client_id, width, height, camera, orbit_angle_rad, eye_m, target_m,
                                  hud, legend, distance_m, height_m, format)
        with self._cond:
            req.request_id = self._next_request_id
            self._next_request_id += 1
            rid = req.request_id
            encoded = req.encode()
            t0 = time.monotonic()
            refused_before = self._refused_answers
            seen_bad = [0]

            def resend_now() -> bool:  # a corrupt frame arrived since the last send: ask again at once
                if self._bad_frames[rid] <= seen_bad[0]:
                    return False
                seen_bad[0] = self._bad_frames[rid]
                return True

            def answered(sends: int) -> bool:
                if rid in self._frames:
                    return True
                refusal = self._frame_refusals.get(rid)
                # Every copy sent waits in the renderer's queue: when a resend finds it full, an
                # earlier copy is still to be answered.
                return refusal is not None and not (sends > 1 and "queue full" in refusal.error)

            self._pending_frames.add(rid)
            try:
                # Rendering takes a while (seconds on a loaded machine): resend after a generous silence.
                ok, attempts = self._send_until(self.channel("FRAME_REQUEST"), encoded, timeout_s,
                                                max(1.0, self.retry_interval_s), 4.0, answered, resend_now)
                crc_failures = self._bad_frames[rid]
                if not ok and rid in self._frame_refusals:
                    f = self._frame_refusals[rid]
                elif not ok:
                    what = (f"timeout: no valid frame for request {rid} within {timeout_s:g} s after {attempts} "
                            f"attempts ({crc_failures} failed the crc32 check) on {self._endpoint_text()}")
                    if self._refused_answers > refused_before:
                        raise AuthenticationError(f"{self._auth_error}; {what} (every frame was refused)")
                    raise RequestTimeout(self._timeout_text(what))
                else:
                    f = self._frames[rid] if rid in self._frames else self._frame_refusals[rid]
            finally:
                self._pending_frames.discard(rid)
                self._frames.pop(rid, None)
                self._frame_refusals.pop(rid, None)
                self._bad_frames.pop(rid, None)
        if not f.ok:
            raise RequestError("frame", f.error, f)
        image, png = decode_frame_image(f)
        return Frame(image=image, tick=f.tick, width=f.width, height=f.height, render_ms=f.render_ms, png=png,
                     attempts=attempts, crc_failures=crc_failures, latency_ms=(time.monotonic() - t0) * 1000.0)

    # ------------------------------------------------------------------ what the server publishes

    def latest_state(self) -> Optional[State]:
        """The last STATE received (None before the first)."""
        with self._cond:
            msg, obj = self._state_msg, self._state_obj
        if msg is None:
            return None
        if obj is None:
            obj = State(msg)
            with self._cond:
                if self._state_msg is msg:
                    self._state_obj = obj
        return obj

    def wait_state(self, after_tick: int = -1, timeout_s: Optional[float] = None) -> State:
        """The first STATE with tick > ``after_tick`` (-1: the next STATE to arrive)."""
        self._check_open()
        timeout_s = self.timeout_s if timeout_s is None else timeout_s
        with self._cond:
            seen = self._states_received

            def ready() -> bool:
                if self._state_msg is None:
                    return False
                if after_tick < 0:
                    return self._states_received > seen
                return self._state_msg.tick > after_tick
            if not self._cond.wait_for(lambda: ready() or self._closed, timeout_s):
                cond = "newer than tick %d " % after_tick if after_tick >= 0 else ""
                raise RequestTimeout(self._timeout_text(
                    f"timeout: no STATE {cond}on {self.channel('STATE')} within {timeout_s:g} s "
                    f"({self._endpoint_text()}); is tunesim-server running?"))
            self._check_open()
        return self.latest_state()

    def wait_tick(self, tick: int, timeout_s: Optional[float] = None) -> State:
        """The first STATE with tick >= ``tick``."""
        return self.wait_state(tick - 1, timeout_s)

    def states(self, max_queue: int = 1000, timeout_s: Optional[float] = None) -> StateStream:
        """A stream of every STATE from now on: ``for s in client.states(): ...`` (close it, or use
        it as a context manager, when done)."""
        self._check_open()
        stream = StateStream(self, max_queue, self.timeout_s if timeout_s is None else timeout_s)
        with self._cond:
            self._streams.append(stream)
        return stream

    def _remove_stream(self, stream: StateStream) -> None:
        with self._cond:
            if stream in self._streams:
                self._streams.remove(stream)
            self._cond.notify_all()

    def on_state(self, callback: Callable[[State], None]) -> Subscription:
        """Calls ``callback(state)`` for every STATE, on the receive thread (keep it short;
        exceptions are logged). Returns a handle whose ``cancel()`` removes it (also a context
        manager)."""
        return self._add_callback("STATE", callback)

    def on_status(self, callback: Callable[[dict], None]) -> Subscription:
        """Calls ``callback(status)`` for every STATUS (1 Hz), a dict as latest_status()'s."""
        return self._add_callback("STATUS", callback)

    def on_tuning(self, callback: Callable[[dict], None]) -> Subscription:
        """Calls ``callback(tuning)`` for every TUNING, a dict as latest_tuning()'s."""
        return self._add_callback("TUNING", callback)

    def on_events(self, callback: Callable[[dict], None]) -> Subscription:
        """Calls ``callback(events)`` for every EVENTS message (a dict: tick, events [...])."""
        return self._add_callback("EVENTS", callback)

    def _add_callback(self, channel: str, callback: Callable) -> Subscription:
        self._check_open()
        sub = Subscription(self, channel, callback)
        with self._cond:
            self._callbacks[channel].append(sub)
        return sub

    def _remove_callback(self, sub: Subscription) -> None:
        with self._cond:
            if sub in self._callbacks[sub.channel]:
                self._callbacks[sub.channel].remove(sub)

    @property
    def states_received(self) -> int:
        with self._cond:
            return self._states_received

    def latest_status(self) -> Optional[dict]:
        """The last STATUS (1 Hz) as a dict of status_t fields, None before the first."""
        with self._cond:
            s = self._status
        return None if s is None else message_to_dict(s)

    def wait_status(self, timeout_s: Optional[float] = None) -> dict:
        """The next STATUS to arrive."""
        timeout_s = self.timeout_s if timeout_s is None else timeout_s
        with self._cond:
            seen = self._status_count
            if not self._cond.wait_for(lambda: self._status_count > seen or self._closed, timeout_s):
                raise RequestTimeout(self._timeout_text(
                    f"timeout: no STATUS on {self.channel('STATUS')} within {timeout_s:g} s ({self._endpoint_text()})"))
            self._check_open()
            s = self._status
        return message_to_dict(s)

    def latest_tuning(self) -> Optional[dict]:
        """The last TUNING as a dict (revision, applied_tick, source, designer_toml, derived_json)."""
        with self._cond:
            t = self._tuning
        return None if t is None else message_to_dict(t)

    def take_events(self) -> list[dict]:
        """Every EVENTS message received since the last call, as dicts, oldest first."""
        with self._cond:
            out = list(self._events)
            self._events.clear()
        return [message_to_dict(e) for e in out]

    @property
    def auth_error(self) -> str:
        """Why the last refused message was refused ("" when none was)."""
        with self._cond:
            return self._auth_error
