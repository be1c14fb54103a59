"""tunesim.Sim in-process and a real tunesim-server, given the same track, tuning and inputs,
publish the same STATE bytes: the package runs the daemon's own sim path, not a copy of it.

Only the authentication trailer (the last 40 bytes: auth_counter and auth_tag[32]) differs, since
the daemon signs its STATE and Sim.state_message() leaves it zero. The loop fields that the
daemon takes from its clock and replay system rather than from the world (paused, run mode,
speed factor, replay mode, tuning revision) are passed through from the daemon's message.
"""

from __future__ import annotations

import os
import sys

import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # the helper beside, whatever pytest's import mode
import _client_daemon as support  # noqa: E402
from _client_daemon import REPO  # noqa: E402

import tunesim  # noqa: E402

AUTH_TRAILER_BYTES = 8 + 32
TRACK = REPO / "data" / "tracks" / "gym.toml"
TUNING = REPO / "data" / "tunings" / "default.toml"


# The daemon fixture (conftest.py) with these settings: a daemon of its own, so its world starts at
# tick 0 untouched by other tests.
DAEMON_NAME = "pytest-same"
DAEMON_PORT_OFFSET = 1
DAEMON_EXTRA = ("--track", str(TRACK), "--tuning", str(TUNING))


def sim_bytes_like(sim: tunesim.Sim, daemon_state) -> bytes:
    raw = daemon_state.raw
    return sim.state_message(paused=bool(raw.paused), run_mode=raw.run_mode, speed_factor=raw.speed_factor,
                             replay_mode=raw.replay_mode, tuning_revision=raw.tuning_revision)


def test_sim_state_equals_the_daemons_state_bytes_for_the_same_inputs(daemon):
    sim = tunesim.Sim(TRACK, TUNING)
    # Three spells of driving: throttle and steer, then braking, then coasting with a handbrake pull.
    spells = [(dict(throttle=0.6, brake=0.0, steer=0.15, handbrake=0.0), 800),
              (dict(throttle=0.0, brake=0.5, steer=-0.1, handbrake=0.0), 200),
              (dict(throttle=0.0, brake=0.0, steer=0.0, handbrake=0.8), 150)]
    with daemon.client(timeout_s=30) as c:
        tick = c.pause().tick
        assert tick == 0 and sim.tick == 0
        compared = 0
        speeds = []
        for values, ticks in spells:
            ack = c.send_input(**values)
            assert ack.applied_tick == tick + 1  # paused: held from the next simulated tick
            sim.set_input(**values)
            assert c.step(ticks).tick == tick + ticks
            tick += ticks
            sim.step(ticks)
            s = c.wait_tick(tick)
            assert s.tick == tick == sim.tick
            daemon_bytes = s.raw.encode()
            ours = sim_bytes_like(sim, s)
            assert len(ours) == len(daemon_bytes)
            body = len(daemon_bytes) - AUTH_TRAILER_BYTES
            if ours[:body] != daemon_bytes[:body]:
                first = next(i for i in range(body) if ours[i] != daemon_bytes[i])
                pytest.fail(f"tick {tick}: STATE bytes differ first at byte {first} of {body}")
            compared += 1
            speeds.append(float(sim.state()["speed_m_per_s"]))
        assert compared == len(spells)
        # The car really moved, so equal bytes are not two resting cars: 0.8 s at 60 % throttle
        # from rest (about 3 m/s^2 in first gear once the tyres bite) is well over 1.5 m/s, and the
        # braking spell then slows it.
        assert speeds[0] > 1.5 and speeds[1] < speeds[0]
