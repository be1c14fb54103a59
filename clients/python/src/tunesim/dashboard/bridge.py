"""The dashboard's side of the bus: one tunesim.Client, STATE reduced to plot rows, events,
the latest frame, and the requests the page makes.

STATE arrives on the Client's receive thread; each one becomes one short row (ROW_FIELDS) in a
bounded queue that the web server drains and pushes to every page. Frames are fetched by a
thread of their own, only while a page is connected and at most ``max_fps`` per second, so an
idle dashboard costs the daemon nothing.
"""

from __future__ import annotations

import collections
import json
import threading
import time
from typing import Any, Optional

from ..client import Client, RequestError

# One plot row: tick, sim time, then per-car and per-wheel values (wheels FL, FR, RL, RR).
ROW_FIELDS = (["tick", "sim_time_s", "speed_m_per_s", "engine_rpm", "gear", "tuning_revision"]
              + [f"compression_{w}" for w in range(4)] + [f"normal_force_n_{w}" for w in range(4)]
              + [f"slip_ratio_{w}" for w in range(4)] + [f"slip_angle_rad_{w}" for w in range(4)])
CAMERAS = ("chase", "orbit", "top")
_ROW_QUEUE = 20000  # 200 s of STATE at the daemon's default 100 Hz


def state_row(s) -> list:
    w = s.wheels
    return ([int(s.tick), round(float(s.sim_time_s), 6), float(s.speed_m_per_s), float(s.engine_rpm), int(s.gear),
             int(s.tuning_revision)]
            + [float(x) for x in w.suspension_compression] + [float(x) for x in w.normal_force_n]
            + [float(x) for x in w.slip_ratio] + [float(x) for x in w.slip_angle_rad])


def state_summary(s) -> dict:
    return {"tick": int(s.tick), "sim_time_s": float(s.sim_time_s), "paused": bool(s.paused),
            "run_mode": int(s.run_mode), "speed_factor": float(s.speed_factor), "replay_mode": int(s.replay_mode),
            "tuning_revision": int(s.tuning_revision), "gear": int(s.gear), "auto_gearbox": bool(s.auto_gearbox),
            "damper_clamp_hits": int(s.damper_clamp_hits), "grip_loss_ticks": int(s.grip_loss_ticks)}


class _Page:
    def __init__(self) -> None:
        self.rows: collections.deque = collections.deque(maxlen=_ROW_QUEUE)
        self.events: collections.deque = collections.deque(maxlen=1000)


class Bridge:
    def __init__(self, client: Client, max_fps: float = 10.0, frame_size=(640, 360)):
        self.client = client
        self.max_fps = max_fps
        self.frame_size = frame_size
        self.camera = "chase"
        self._lock = threading.Lock()
        self._pages: dict[Any, _Page] = {}  # one queue per connected page
        self._summary: Optional[dict] = None
        self.rows_dropped = 0
        self._frame_png: Optional[bytes] = None
        self._frame_info: dict = {"id": 0}
        self._wake = threading.Condition(self._lock)
        self._closed = False
        self._subs = [client.on_state(self._on_state), client.on_events(self._on_events),
                      client.on_status(self._on_status)]
        self._frame_thread = threading.Thread(target=self._frame_loop, name="dashboard-frames", daemon=True)
        self._frame_thread.start()

    def close(self) -> None:
        with self._lock:
            self._closed = True
            self._wake.notify_all()
        for s in self._subs:
            s.cancel()
        self._frame_thread.join(10)

    # ---------------------------------------------------------------- bus -> page

    def _on_state(self, s) -> None:
        row = state_row(s)
        summary = state_summary(s)
        with self._lock:
            for page in self._pages.values():
                if len(page.rows) == page.rows.maxlen:
                    self.rows_dropped += 1
                page.rows.append(row)
            self._summary = summary

    def _on_status(self, st: dict) -> None:
        # A paused daemon publishes no STATE, but STATUS still comes: the clock readout from it.
        with self._lock:
            if self._summary is not None and self._summary["tick"] > int(st.get("tick", -1)):
                return
            summary = dict(self._summary or {"tuning_revision": -1, "replay_mode": 0, "gear": 0,
                                              "auto_gearbox": False, "damper_clamp_hits": 0, "grip_loss_ticks": 0})
            for k in ("tick", "sim_time_s", "paused", "run_mode", "speed_factor", "tuning_revision", "replay_mode"):
                if k in st:
                    summary[k] = st[k]
            self._summary = summary

    def _on_events(self, msg: dict) -> None:
        out = []
        for e in msg.get("events", []):
            item = {"tick": int(msg.get("tick", -1)), "kind": int(e["kind"]), "name": e["name"],
                    "wheel": int(e["wheel"]), "value": float(e["value"]), "text": e["text"]}
            if item["name"] == "DESYNC":
                try:  # {tick, component, fields: [{field, recorded, replayed}]}
                    item["desync"] = json.loads(e["text"])
                except ValueError:
                    item["desync"] = {"text": e["text"]}
            out.append(item)
        if out:
            with self._lock:
                for page in self._pages.values():
                    page.events.extend(out)

    def take(self, key) -> tuple[list, list, Optional[dict], dict]:
        """The page's rows and events since its last call, the latest state summary and frame info."""
        with self._lock:
            page = self._pages[key]
            rows, events = list(page.rows), list(page.events)
            page.rows.clear()
            page.events.clear()
            return rows, events, self._summary, dict(self._frame_info)

    # ---------------------------------------------------------------- frames

    def page_joined(self, key) -> None:
        with self._lock:
            self._pages[key] = _Page()
            self._wake.notify_all()

    def page_left(self, key) -> None:
        with self._lock:
            self._pages.pop(key, None)

    def set_camera(self, camera: str) -> None:
        if camera not in CAMERAS:
            raise ValueError(f"camera = '{camera}' is not one of {', '.join(CAMERAS)}")
        self.camera = camera

    def frame_png(self) -> tuple[Optional[bytes], dict]:
        with self._lock:
            return self._frame_png, dict(self._frame_info)

    def _frame_loop(self) -> None:
        last_start = 0.0
        while True:
            with self._lock:
                self._wake.wait_for(lambda: self._closed or (bool(self._pages) and self.max_fps > 0))
                if self._closed:
                    return
            wait = last_start + 1.0 / self.max_fps - time.monotonic()
            if wait > 0:
                time.sleep(wait)
            last_start = time.monotonic()
            try:
                f = self.client.frame(self.frame_size[0], self.frame_size[1], self.camera, legend=True,
                                      timeout_s=60.0)  # a first frame takes seconds on a loaded host
            except Exception as e:  # the daemon busy or away: say so on the page, try again later
                with self._lock:
                    self._frame_info = dict(self._frame_info, error=str(e))
                time.sleep(1.0)
                continue
            with self._lock:
                self._frame_png = f.png
                self._frame_info = {"id": self._frame_info["id"] + 1, "tick": int(f.tick),
                                    "render_ms": float(f.render_ms), "camera": self.camera,
                                    "width": int(f.width), "height": int(f.height)}

    # ---------------------------------------------------------------- page -> bus

    def control(self, action: str, body: dict) -> dict:
        return retry_busy(lambda: self._control(action, body))

    def _control(self, action: str, body: dict) -> dict:
        c = self.client
        if action == "pause":
            r = c.pause()
        elif action == "play":
            r = c.play()
        elif action == "step":
            count = body.get("count", 1)
            if not isinstance(count, int) or isinstance(count, bool):
                raise ValueError(f"count = {count!r} must be an integer in [1, 1000000]")
            r = c.step(count, timeout_s=max(c.timeout_s, count / 1000.0 + 10.0))
        elif action == "reset":
            r = c.reset_car()
        elif action == "run_mode":
            r = c.set_run_mode(str(body.get("mode", "")), float(body.get("factor", 1.0)))
        elif action == "revert":
            r = c.revert(int(body.get("tick", -1)))
        elif action == "replay":
            r = c.replay(int(body.get("from_tick", -1)), int(body.get("to_tick", -1)))
        else:
            raise ValueError(f"action = '{action}' is not one of pause, play, step, reset, run_mode, revert, replay")
        return {"ok": r.ok, "tick": r.tick, "payload": r.payload}

    def set_parameter(self, key: str, value: Any) -> dict:
        return retry_busy(lambda: self.client.tune_set({key: value}))

    def tuning(self) -> dict:
        """GET_TUNING plus the solver's full report of that tuning at the daemon's step (the
        daemon's reply has the physics and binding limits; the stability report and damper
        clamps come from the same solver in-process, tunesim.tuning_report)."""
        t = retry_busy(self.client.tune_get)
        s = self.client.latest_state()
        dt_s = float(s.tick_dt_s) if s is not None else 0.001
        try:
            t["report"] = _report(t.get("designer_toml", ""), dt_s)
        except (ValueError, OSError, ImportError, AttributeError) as e:
            t["report_error"] = str(e)
        return t

    def history(self) -> dict:
        return retry_busy(self.client.history)


def retry_busy(fn, attempts: int = 20, wait_s: float = 0.25):
    """``fn()``, again while the daemon answers "server busy ... retry" (it sheds requests that
    waited too long on a loaded host; nothing was applied), at most ``attempts`` times."""
    for i in range(attempts):
        try:
            return fn()
        except RequestError as e:
            if "busy" not in str(e) or i == attempts - 1:
                raise
            time.sleep(wait_s)


def _report(designer_toml: str, dt_s: float) -> dict:
    import tempfile

    import tunesim

    with tempfile.TemporaryDirectory(prefix="tunesim-dashboard-") as d:
        path = f"{d}/in_force.toml"
        with open(path, "w", encoding="utf-8") as f:
            f.write(designer_toml)
        return tunesim.tuning_report(path, dt_s=dt_s, force=True)


__all__ = ["Bridge", "CAMERAS", "ROW_FIELDS", "RequestError", "state_row"]
