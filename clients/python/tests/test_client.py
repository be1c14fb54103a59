"""tunesim.Client against a real tunesim-server process (started paused by the fixture)."""

from __future__ import annotations

import math
import os
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # the helper beside, whatever pytest's import mode
import _client_daemon as support  # noqa: E402
from _client_daemon import write_key
from tunesim.client import Client, RequestError, RequestTimeout, State
from tunesim._messages import request_t


# daemon: the module's tunesim-server, from conftest.py.


@pytest.fixture
def client(daemon):
    # Generous waits: ./test.sh runs this beside the C++ tests on two cores.
    with daemon.client(timeout_s=30) as c:
        c.pause()
        yield c


def current_tick(c: Client) -> int:
    # PAUSE answers with the world tick when it was applied; GET_STATUS's tick can lag the
    # reply of a STEP just answered by one tick.
    return c.pause().tick


def test_status_is_this_daemons_and_authenticated(client, daemon):
    s = client.status()
    assert s["instance"] == daemon.instance
    assert s["auth_mode"] == "hmac-sha256"
    assert s["paused"]


def test_input_is_acknowledged_and_applied_on_the_next_tick(client):
    t0 = current_tick(client)
    ack = client.send_input(throttle=0.25, steer=-0.1)
    # Paused: an input is acknowledged for the next tick to be simulated.
    assert ack.applied_tick == t0 + 1
    assert ack.attempts >= 1
    client.step(1)
    s = client.wait_tick(t0 + 1)
    assert s.tick == t0 + 1
    assert s.throttle == 0.25 and s.steer == -0.1
    # Values are held until changed: the next input changes only the throttle.
    client.send_input(throttle=0.0)
    client.step(1)
    s = client.wait_tick(t0 + 2)
    assert s.throttle == 0.0 and s.steer == -0.1
    client.send_input(steer=0.0)


def test_input_out_of_range_is_refused_naming_the_field(client):
    with pytest.raises(ValueError, match=r"throttle = 1\.5 out of range \[0, 1\]"):
        client.send_input(throttle=1.5)
    # Unchecked here, the daemon refuses it with the same field and range.
    with pytest.raises(RequestError, match=r"throttle = 1\.5 out of range \[0, 1\]"):
        client.send_input(throttle=1.5, validate=False)
    with pytest.raises(ValueError, match="event = 'jump' is not one of"):
        client.send_input(events=["jump"])


def test_step_advances_exactly_that_many_ticks_on_a_paused_server(client):
    t0 = current_tick(client)
    r = client.step(100)
    assert r.payload == {"from_tick": t0, "to_tick": t0 + 100, "count": 100}
    assert r.tick == t0 + 100
    s = client.wait_tick(t0 + 100)
    assert s.tick == t0 + 100 and s.paused
    time.sleep(0.3)  # paused: nothing more is simulated
    assert current_tick(client) == t0 + 100
    with pytest.raises(ValueError, match=r"count = 0 out of range \[1, 1000000\]"):
        client.step(0)


def test_a_retried_request_id_is_answered_from_the_cache_not_applied_again(client):
    t0 = current_tick(client)
    first = client.request(request_t.STEP, count=7)
    again = client.request(request_t.STEP, count=7, request_id=first.request_id)
    assert first.ok and again.ok
    assert again.payload == first.payload == {"from_tick": t0, "to_tick": t0 + 7, "count": 7}
    assert current_tick(client) == t0 + 7


def test_tune_set_raises_the_revision_and_a_bad_value_names_key_and_range(client):
    rev = client.tune_get()["revision"]
    out = client.tune_set({"suspension": {"damping_factor": 0.55}})
    assert out["revision"] == rev + 1
    assert client.tune_get()["revision"] == rev + 1
    t = current_tick(client)
    client.step(1)
    assert client.wait_tick(t + 1).tuning_revision == rev + 1
    with pytest.raises(RequestError) as e:
        client.tune_set({"suspension.damping_factor": 1.5})
    assert "suspension.damping_factor = 1.5" in str(e.value) and "[0, 1]" in str(e.value)
    with pytest.raises(RequestError, match="no_such_key"):
        client.tune_set({"suspension.no_such_key": 1})
    assert client.tune_get()["revision"] == rev + 1


def test_state_arrays_stream_and_callback(client):
    t0 = current_tick(client)
    seen: list[int] = []
    lock = threading.Lock()

    def on_state(s: State) -> None:
        with lock:
            seen.append(s.tick)

    with client.on_state(on_state), client.states() as stream:
        client.step(50)
        streamed = []
        while not streamed or streamed[-1] < t0 + 50:
            streamed.append(stream.get(timeout_s=5).tick)
    assert streamed == sorted(set(streamed)) and streamed[-1] == t0 + 50
    with lock:
        assert seen[: len(streamed)] == streamed
    s = client.latest_state()
    assert s.tick == t0 + 50
    assert s.position_m.shape == (3,) and s.position_m.dtype == np.float64
    assert s.orientation_wxyz.shape == (4,)
    assert math.isclose(float(np.linalg.norm(s.orientation_wxyz)), 1.0, abs_tol=1e-9)  # a unit quaternion
    assert s.wheels.suspension_compression.shape == (4,)
    assert s.wheels.contact_point_m.shape == (4, 3)
    assert s.wheels.in_contact.dtype == np.bool_
    # The speed field is the norm of the velocity field: both decoded into the right places.
    assert math.isclose(s.speed_m_per_s, float(np.linalg.norm(s.velocity_m_per_s)), rel_tol=1e-9, abs_tol=1e-12)


def test_car_at_rest_carries_its_weight_on_the_wheels(client):
    # After a reset and 3 s standing still on the flat start, the four normal forces carry the
    # car: (car_mass 1200 kg + 4 wheels x 10 kg, data/tunings/default.toml) x 9.81 m/s^2 = 12164 N.
    client.reset_car()
    t0 = current_tick(client)
    client.step(3000, timeout_s=30)
    s = client.wait_tick(t0 + 3000)
    assert s.speed_m_per_s < 0.01
    assert abs(float(s.wheels.normal_force_n.sum()) - 1240 * 9.81) < 0.01 * 12164


def test_frame_is_an_rgb_array_showing_the_sky_colours(client):
    # A free camera 30 m up, looking 1.0 rad above the horizon away from the sun (SkyParams
    # defaults in sim_server/render/sky_params.hpp: azimuth 0.6 rad, elevation 0.2 rad). With
    # fov_y = 1.0 rad the top rows look 1.5 rad up, where sky_cube.frag.glsl gives its zenith
    # colour (0.03, 0.02, 0.16) (elevation sin(1.5) = 0.997 > 0.95), mixed with the wide red glow
    # (0.95, 0.18, 0.22) by 0.85 exp(-a^2 / (2 0.55^2)): the angle a to the sun has
    # cos a = sin 1.5 sin 0.2 - cos 1.5 cos 0.2 = 0.129, a = 1.442 rad, so the weight is 0.027:
    # (0.03 + 0.027 x 0.92, 0.02 + 0.027 x 0.16, 0.16 + 0.027 x 0.06) = (0.055, 0.024, 0.162),
    # i.e. RGB (14, 6, 41) of 255. No clouds above elevation 0.75; stars are single pixels, so
    # the median is taken over the centre of the top rows.
    az, el, up = 0.6 + math.pi, 0.2, 1.0
    eye = (0.0, 0.0, 30.0)
    target = (eye[0] + 100 * math.cos(up) * math.cos(az), eye[1] + 100 * math.cos(up) * math.sin(az),
              eye[2] + 100 * math.sin(up))
    # Software rendering on a loaded machine: a generous wait (the first frame also builds the sky).
    f = client.frame(320, 180, "free", eye_m=eye, target_m=target, hud=False, timeout_s=60)
    assert f.image.shape == (180, 320, 3) and f.image.dtype == np.uint8
    assert (f.width, f.height) == (320, 180) and f.png[:8] == b"\x89PNG\r\n\x1a\n"
    top = f.image[0:4, 128:192].reshape(-1, 3).astype(int)
    median = np.median(top, axis=0)
    assert np.all(np.abs(median - np.array([14, 6, 41])) <= 6), f"top rows median RGB {median}"
    # Raw RGBA of the same view is the same picture without PNG.
    raw = client.frame(320, 180, "free", eye_m=eye, target_m=target, hud=False, format="rgba", timeout_s=60)
    assert raw.png is None and raw.tick == f.tick
    assert np.array_equal(raw.image, f.image)
    with pytest.raises(ValueError, match=r"width = 8 out of range \[16, 1920\]"):
        client.frame(8, 180)


def test_wrong_key_file_is_refused_by_the_daemon(daemon, client, tmp_path):
    before = client.status()["dropped_by_reason"].get("auth.bad_tag", 0)
    with daemon.client(key_file=str(write_key(tmp_path / "other-key"))) as stranger:
        with pytest.raises(RequestTimeout) as e:
            stranger.status(timeout_s=1.5)
        assert "no reply to status" in str(e.value)
        with pytest.raises(RequestTimeout):
            stranger.send_input(throttle=1.0, timeout_s=0.5)
    after = client.status()["dropped_by_reason"].get("auth.bad_tag", 0)
    assert after > before  # every resend was counted and nothing was answered or applied
    t = current_tick(client)
    client.step(1)
    assert client.wait_tick(t + 1).throttle == 0.0


def test_timeout_names_the_request_and_the_wait(daemon):
    with Client(daemon.url, f"nobody-{os.getpid()}", key_file=str(daemon.key_file)) as c:
        t0 = time.monotonic()
        with pytest.raises(RequestTimeout) as e:
            c.step(5, timeout_s=0.4)
        assert 0.4 <= time.monotonic() - t0 < 2.0
    msg = str(e.value)
    assert "no reply to step" in msg and "within 0.4 s" in msg and f"nobody-{os.getpid()}" in msg
    assert "attempts" in msg and "after 1 attempts" not in msg  # it was resent


def test_drive_daemon_example_runs(daemon):
    example = support.REPO / "clients" / "python" / "examples" / "drive_daemon.py"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in sys.path if p))
    out = subprocess.run([sys.executable, str(example), "--lcm-url", daemon.url, "--instance", daemon.instance,
                          "--key-file", str(daemon.key_file), "--ticks", "500", "--timeout", "30"],
                         capture_output=True, text=True, timeout=120, env=env)
    assert out.returncode == 0, out.stderr
    assert "ticks 500" in out.stdout


def test_run_manoeuvre_reports_metrics_without_moving_the_live_world(client):
    t0 = current_tick(client)
    out = client.run_manoeuvre("settle")
    assert out["manoeuvre"] == "settle"
    assert set(out["metrics"]) >= {"sit_height_error_m", "settle_time_s", "overshoot_m"}
    # The quarter car settles well within the 5 s it is simulated for.
    assert 0 < out["metrics"]["settle_time_s"] < 5.0
    assert current_tick(client) == t0
    with pytest.raises(RequestError, match="no_such_manoeuvre"):
        client.run_manoeuvre("no_such_manoeuvre")


def test_save_load_and_revert_by_name(client):
    t0 = current_tick(client)
    client.step(200)
    name = f"pyclient-{os.getpid()}.tsr"
    info = client.save(name)
    assert isinstance(info, dict)
    with pytest.raises(RequestError, match="overwrite|exists"):
        client.save(name)  # never overwritten unless asked
    client.save(name, overwrite=True)
    with pytest.raises(RequestError):
        client.load("../outside.tsr")  # only plain names inside the data directory
    loaded = client.load(name)
    assert loaded["history"]["last_tick"] == t0 + 200  # the file ends where it was saved
    reverted = client.revert(t0 + 100)
    # At the snapshot at or before that tick (one every 100 ticks), so after t0.
    assert t0 < reverted.payload["tick"] <= t0 + 100
    assert reverted.tick == reverted.payload["tick"]
    # LOAD left the daemon replaying the file; TAKEOVER makes it live again for the other tests.
    assert client.history()["mode"] == "replaying"
    client.takeover()
    assert client.history()["mode"] != "replaying"


def test_one_client_serves_many_threads(client):
    # The dashboard's use: requests, inputs and STATE reads from several threads at once.
    errors: list[BaseException] = []

    def work(i: int) -> None:
        try:
            for _ in range(5):
                assert client.status()["instance"]
                client.send_input(steer=0.0)
                client.latest_state()
        except BaseException as e:  # noqa: BLE001 - reported below
            errors.append(e)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors, errors


def test_status_tuning_and_events_reach_their_callbacks(client):
    got: dict[str, list] = {"status": [], "tuning": [], "events": []}
    arrived = threading.Condition()

    def collect(name):
        def run(msg: dict) -> None:
            with arrived:
                got[name].append(msg)
                arrived.notify_all()
        return run

    def wait_for(pred) -> bool:
        with arrived:
            return arrived.wait_for(pred, timeout=10)

    with client.on_status(collect("status")), client.on_tuning(collect("tuning")), \
            client.on_events(collect("events")):
        rev = client.tune_set({"suspension.damping_factor": 0.5})["revision"]
        client.reset_car()
        client.step(2)
        assert wait_for(lambda: any(t["revision"] == rev for t in got["tuning"]))
        assert wait_for(lambda: any(e["name"] == "CAR_RESET" for m in got["events"] for e in m["events"])), \
            [(m["tick"], [e["name"] for e in m["events"]]) for m in got["events"]]
        assert wait_for(lambda: got["status"])  # 1 Hz
    assert got["status"][0]["instance"] == client.instance
    assert client.latest_tuning()["revision"] >= rev
