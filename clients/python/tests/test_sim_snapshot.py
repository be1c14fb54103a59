"""Snapshots: the replay module's images and CRCs. A restore gives back the same CRC and, with
the same inputs, the same future bit for bit."""

from __future__ import annotations

import numpy as np

import tunesim

from conftest import REPO


def drive(sim: tunesim.Sim, ticks: int, seed: int) -> list[int]:
    """Varying inputs (seeded), a CRC every 250 ticks."""
    rng = np.random.default_rng(seed)
    crcs = []
    for k in range(ticks // 250):
        sim.set_input(throttle=float(rng.uniform(0.2, 0.8)), steer=float(rng.uniform(-0.3, 0.3)))
        if k == 3:
            sim.send_event("shift_down")
        sim.step(250)
        crcs.append(sim.crc())
    return crcs


def test_restore_gives_the_same_crc_and_the_same_future():
    sim = tunesim.Sim("gym")
    drive(sim, 2000, seed=1)
    snap = sim.snapshot()
    assert snap.tick == 2000 == sim.tick
    assert snap.crc == sim.crc()
    future = drive(sim, 3000, seed=2)
    end_state = sim.state_vector().copy()
    assert sim.crc() != snap.crc

    sim.restore(snap)
    assert sim.tick == 2000 and sim.crc() == snap.crc
    assert drive(sim, 3000, seed=2) == future
    assert np.array_equal(sim.state_vector(), end_state)


def test_a_restored_snapshot_carries_over_to_another_sim():
    a = tunesim.Sim("gym")
    drive(a, 1000, seed=3)
    snap = a.snapshot()
    b = tunesim.Sim("gym", suspension__damping_factor=0.3)  # the snapshot holds the tuning in force too
    assert b.crc() != snap.crc
    b.restore(snap)
    assert b.crc() == snap.crc
    assert drive(a, 1000, seed=4) == drive(b, 1000, seed=4)


def test_crc_sees_a_different_input():
    a, b = tunesim.Sim("gym"), tunesim.Sim("gym")
    a.set_input(throttle=0.5)
    b.set_input(throttle=0.5000001)
    a.step(10)
    b.step(10)
    assert a.crc() != b.crc()
    comps_a, comps_b = a.component_crcs(), b.component_crcs()
    assert set(comps_a) >= {"chassis", "wheels", "input"}
    assert comps_a["input"] != comps_b["input"]


def test_a_snapshot_pickles_and_rebuilds_with_the_same_crcs():
    import pickle

    sim = tunesim.Sim("gym")
    drive(sim, 500, seed=5)
    snap = sim.snapshot()
    back = pickle.loads(pickle.dumps(snap))
    assert (back.tick, back.crc, back.component_crcs, back.data) == (snap.tick, snap.crc, snap.component_crcs, snap.data)
    other = tunesim.Sim("gym")
    other.restore(back)
    assert other.crc() == snap.crc
    # The CRCs are recomputed from the images: a flipped byte shows.
    data = bytearray(snap.data)
    data[len(data) // 2] ^= 1
    assert tunesim.Snapshot(snap.tick, bytes(data), snap.offsets).crc != snap.crc
    import pytest

    with pytest.raises(ValueError, match="snapshot offsets"):
        tunesim.Snapshot(snap.tick, snap.data, snap.offsets[:-1])


def test_crcs_are_zlib_crc32_of_the_images():
    # sim_server/replay/snapshot.hpp: one CRC-32 (zlib's) per component image, and the whole
    # snapshot's CRC is the CRC-32 of the component CRCs as little-endian uint32s.
    import struct
    import zlib

    sim = tunesim.Sim("gym")
    drive(sim, 500, seed=6)
    snap = sim.snapshot()
    images = [snap.data[a:b] for a, b in zip(snap.offsets, snap.offsets[1:])]
    assert [zlib.crc32(i) for i in images] == snap.component_crcs
    assert zlib.crc32(struct.pack(f"<{len(images)}I", *snap.component_crcs)) == snap.crc


def golden_crcs(tick: int) -> list[int]:
    """A 'crc TICK WHOLE COMPONENTS...' line of the golden determinism pin, which the C++ probe's
    SimLoop + ReplaySystem recorded (tests/determinism/determinism_probe.cpp)."""
    for line in (REPO / "tests" / "golden" / "gym_drive.golden").read_text().splitlines():
        fields = line.split()
        if fields[:2] == ["crc", str(tick)]:
            return [int(f, 16) for f in fields[2:]]
    raise AssertionError(f"no crc line for tick {tick} in the golden pin")


def test_crcs_equal_the_daemons_replay_recording():
    # Tick 0 of the golden drive: the gym track, default tuning, nothing applied yet.
    sim = tunesim.Sim("gym")
    assert [sim.crc(), *sim.snapshot().component_crcs] == golden_crcs(0)
    # At 30 s the drive retunes (damping factor 0.7, friction 0.95): from then on the recorded
    # 'tuning' component is that tuning's physics, whatever the car does.
    retuned = tunesim.Sim("gym", suspension__damping_factor=0.7, tyre__friction_coefficient=0.95)
    names = list(retuned.component_crcs())
    at_31000 = golden_crcs(31000)[1:]
    assert retuned.component_crcs()["tuning"] == at_31000[names.index("tuning")]
    assert sim.component_crcs()["tuning"] != at_31000[names.index("tuning")]
