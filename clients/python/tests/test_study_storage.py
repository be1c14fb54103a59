"""The study's journal storage (tunesim.study.storage) without a cluster: a torn last line (a
crash mid-write) is cut off when the driver opens the folder and nothing before it is lost; the
flock lock of a process killed with -9 while holding it is free at once; an older output folder
holding only study.db is opened as SQLite."""

from __future__ import annotations

import json
import multiprocessing
import os
import signal
import time
from pathlib import Path

import optuna

from tunesim.study.storage import FlockLock, location, open_storage


def _study(out: Path) -> optuna.Study:
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    return optuna.create_study(study_name="s", storage=open_storage(out), load_if_exists=True)


def _told(out: Path) -> list[tuple[int, float]]:
    study = optuna.load_study(study_name="s", storage=open_storage(out, writer=False))
    return [(t.number, t.value) for t in study.get_trials(deepcopy=False) if t.state.name == "COMPLETE"]


def test_a_torn_last_line_is_cut_and_the_study_goes_on(tmp_path: Path) -> None:
    study = _study(tmp_path)
    for i in range(3):
        study.tell(study.ask({"x": optuna.distributions.FloatDistribution(0, 1)}), float(i))
    journal = tmp_path / "study.journal"
    assert location(tmp_path) == journal
    before = journal.read_bytes()
    assert before.endswith(b"\n")
    with open(journal, "ab") as f:  # what a crash in the middle of an append leaves
        f.write(b'{"op_code":4,"worker_id":"x","trial_')
    again = _study(tmp_path)
    # The torn part went, nothing before it did, and every line is whole JSON again (opening the
    # study appended a line or two of its own: Optuna tries to create it first).
    after = journal.read_bytes()
    assert after.startswith(before) and b"trial_" not in after[len(before):]
    assert all(json.loads(line) for line in after.splitlines())
    again.tell(again.ask({"x": optuna.distributions.FloatDistribution(0, 1)}), 3.0)
    assert _told(tmp_path) == [(0, 0.0), (1, 1.0), (2, 2.0), (3, 3.0)]


def _hold_lock_forever(path: str, ready: "multiprocessing.synchronize.Event") -> None:
    FlockLock(Path(path)).acquire()
    ready.set()
    time.sleep(600)


def test_the_lock_of_a_killed_holder_is_free_at_once(tmp_path: Path) -> None:
    lock_path = tmp_path / "study.journal.lock"
    ctx = multiprocessing.get_context("spawn")
    ready = ctx.Event()
    holder = ctx.Process(target=_hold_lock_forever, args=(str(lock_path), ready))
    holder.start()
    try:
        assert ready.wait(60)
        os.kill(holder.pid, signal.SIGKILL)
        holder.join(10)
        start = time.monotonic()
        lock = FlockLock(lock_path)
        assert lock.acquire()
        lock.release()
        # Optuna's default symlink lock would wait out its 30 s grace period here.
        assert time.monotonic() - start < 2
    finally:
        if holder.is_alive():
            holder.kill()


def test_an_older_folder_with_study_db_stays_sqlite(tmp_path: Path) -> None:
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    old = optuna.create_study(study_name="s", storage=f"sqlite:///{tmp_path / 'study.db'}")
    old.tell(old.ask({"x": optuna.distributions.FloatDistribution(0, 1)}), 0.5)
    assert location(tmp_path) == tmp_path / "study.db"
    assert _told(tmp_path) == [(0, 0.5)]
    assert not (tmp_path / "study.journal").exists()
