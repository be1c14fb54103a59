"""Sim stepping and state: the same ticks as the C++ manoeuvre runner (tunesim-eval), STATE bytes
as the daemon encodes them, inputs validated as INPUT is, and the GIL released while stepping."""

from __future__ import annotations

import csv
import io
import struct
import threading

import numpy as np
import pytest

import tunesim

from conftest import REPO, run_tool

LAUNCH_TICKS = 3000  # 3 s of full throttle from rest on flat ground: gear shifts, wheelspin, pitch


def drive_launch(sim: tunesim.Sim, ticks: int) -> np.ndarray:
    """The launch manoeuvre by hand: throttle 1 from t = 0 (data/manoeuvres/launch.toml)."""
    sim.set_input(throttle=1.0)
    rows = np.empty(ticks, tunesim.STATE_DTYPE)
    buf = np.empty((), tunesim.STATE_DTYPE)
    for k in range(ticks):
        sim.step(1)
        rows[k] = sim.state(out=buf)
    return rows


def test_state_equals_the_cpp_runner_bit_for_bit():
    # The manoeuvre runner (sim_server/study/runner.cpp) steps the same World with step_world and
    # records height, suspension lengths and normal forces after each tick; at 1000 Hz its
    # telemetry holds every tick, as exact doubles.
    tel = tunesim.evaluate("launch", telemetry_rate_hz=1000)["telemetry"]
    rows = drive_launch(tunesim.Sim("flat"), LAUNCH_TICKS)
    n = LAUNCH_TICKS
    assert len(tel["t_s"]) > n
    assert np.array_equal(rows["sim_time_s"], tel["t_s"][:n])
    assert np.array_equal(rows["position_m"][:, 2], tel["height_m"][:n])
    assert np.array_equal(rows["suspension_length_m"], tel["suspension_length_m"][:n])
    assert np.array_equal(rows["normal_force_n"], tel["normal_force_n"][:n])
    assert np.array_equal(rows["forward_speed_m_per_s"], tel["speed_m_per_s"][:n])
    assert rows["forward_speed_m_per_s"][-1] > 10  # it did accelerate


def test_state_equals_tunesim_eval_csv(tmp_path):
    out = tmp_path / "launch.csv"
    r = run_tool("tunesim-eval", "launch", "--telemetry", str(out), "--rate", "1000")
    assert r.returncode == 0, r.stderr
    csv_rows = list(csv.DictReader(io.StringIO(out.read_text())))[:LAUNCH_TICKS]
    rows = drive_launch(tunesim.Sim("flat"), LAUNCH_TICKS)
    close = dict(rtol=1e-8, atol=1e-12)  # the CSV has 9 significant digits (5e-9 relative)
    assert np.allclose(rows["forward_speed_m_per_s"], [float(c["speed_m_per_s"]) for c in csv_rows], **close)
    assert np.allclose(rows["position_m"][:, 2], [float(c["height_m"]) for c in csv_rows], **close)
    assert np.allclose(rows["suspension_length_m"][:, 3], [float(c["suspension_length_rr_m"]) for c in csv_rows], **close)


def test_state_message_is_the_encoded_state_t():
    sim = tunesim.Sim("gym")
    sim.set_input(throttle=0.5, steer=0.1)
    sim.step(1234)
    msg = sim.state_message(paused=True, run_mode=2, speed_factor=1.0, replay_mode=1, tuning_revision=3)
    s = sim.state()
    # LCM: 8-byte type fingerprint, then fields big-endian in schema order (msgs/state_t.lcm).
    head = ">qqddbbdbq3d4d3d3dddd"
    f = struct.unpack_from(head, msg, 0)
    tick, sim_time, dt, paused, run_mode, speed_factor, replay_mode, revision = f[1:9]
    assert (tick, sim_time, dt) == (1234, s["sim_time_s"], 0.001)
    assert (paused, run_mode, speed_factor, replay_mode, revision) == (1, 2, 1.0, 1, 3)
    pos, quat, vel, angvel = f[9:12], f[12:16], f[16:19], f[19:22]
    assert list(pos) == list(s["position_m"]) and list(quat) == list(s["orientation_wxyz"])
    assert list(vel) == list(s["velocity_m_per_s"]) and list(angvel) == list(s["angular_velocity_rad_per_s"])
    assert f[22:25] == (s["yaw_rad"], s["forward_speed_m_per_s"], s["speed_m_per_s"])
    assert msg[-40:] == bytes(40)  # auth_counter and auth_tag: untagged
    sim.step(1)
    assert sim.state_message() != msg


def test_inputs_are_validated_and_held():
    sim = tunesim.Sim("flat")
    with pytest.raises(ValueError, match=r"throttle = 1.5 is outside the allowed range \[0, 1\]"):
        sim.set_input(throttle=1.5)
    sim.set_input(brake=0.25)
    sim.set_input(steer=-0.5)
    assert sim.inputs == {"throttle": 0.0, "brake": 0.25, "steer": -0.5, "handbrake": 0.0}
    sim.step(1)
    s = sim.state()
    assert (s["brake"], s["steer"]) == (0.25, -0.5)
    with pytest.raises(ValueError, match="event = 'jump'"):
        sim.send_event("jump")
    sim.reset()
    assert sim.inputs["brake"] == 0.0  # a reset puts the inputs to neutral, as the daemon does
    sim.step(1)
    assert ("car_reset", -1, 0.0) in sim.events()


def test_retune_takes_effect_on_the_next_tick():
    sim = tunesim.Sim("flat")
    before = sim.derived()["elasticity_n_per_m"]
    sim.retune(body__car_mass_kg=1500)
    assert sim.derived()["elasticity_n_per_m"] == pytest.approx(before * 1500 / 1200)  # k = M g / (4 x), x fixed
    sim.step(1)
    assert ("tuning_applied", -1, 0.0) in sim.events()
    with pytest.raises(ValueError, match=r"body\.car_mass_kg = 1 is not allowed: must be in \[300, 5000\] kg"):
        sim.retune(body__car_mass_kg=1)


def test_derived_and_stability_reports():
    sim = tunesim.Sim("gym", {"suspension": {"damping_factor": 0.5}})
    d = sim.derived()
    # rest length = max_length / (1 - min_compression_ratio) = 0.4 / 0.8 = 0.5 m (default tuning)
    assert d["rest_length_m"] == pytest.approx(0.5)
    # elasticity = M g / (4 (rest - grounded)) = 1200 * 9.81 / (4 * 0.2) = 14715 N/m
    assert d["elasticity_n_per_m"] == pytest.approx(14715)
    st = sim.stability()
    assert st["effective"]["stable"] is True
    # Body mode: sqrt(k / (M / 4)) / 2 pi = sqrt(14715 / 300) / 2 pi = 1.1146 Hz on a rigid tyre;
    # the tyre's compliance in series lowers it a little.
    assert 0.97 * 1.1146 < st["ride_frequency_hz"] < 1.1146
    assert "damping_factor = 0.5\n" in sim.tuning_toml()


def test_step_releases_the_gil():
    sim = tunesim.Sim("gym")
    sim.set_input(throttle=0.3)
    done = threading.Event()
    t = threading.Thread(target=lambda: (sim.step(100000), done.set()))
    spins = 0
    t.start()
    while not done.is_set():
        spins += 1
    t.join()
    # 100 000 ticks take ~0.25 s; with the GIL held the loop above could not run meanwhile.
    assert spins > 1000, spins
