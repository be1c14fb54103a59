"""The study's Optuna storage in its output folder: Optuna's journal file `OUT/study.journal`
(`optuna-dashboard OUT/study.journal` opens it). An output folder written before the journal,
holding `study.db` (SQLite) and no journal, is opened as SQLite and resumes as before.

Why a journal: Optuna's RDB storage costs the driver milliseconds of CPU per ask, tell and user
attribute (SQLAlchemy sessions, a SQLite commit each), which was most of the study's overhead per
trial. The journal appends one JSON line per operation and replays the file's new lines on read.

Crash safety: each append is one write() of whole lines, so kill -9 of the driver leaves whole
lines in the kernel's page cache, which outlives the process (a torn last line can only come from
a crash of the machine; the driver cuts it off when it opens the storage, and Optuna's reader
ignores an unterminated last line). Optuna's file backend also calls fsync after every append:
on a busy disk that was 5-40 ms of wall time per operation, five operations per trial, all on the
driver while workers wait between batches. JournalFile skips that fsync and the driver calls
sync() once per batch instead, so a crash of the machine (not of the driver) may lose at most the
batch in progress.

The file lock is flock(2) on `study.journal.lock`: the kernel releases it when the process dies,
so a killed driver never leaves a stale lock for the next run to wait out (Optuna's default
symlink lock does, for its grace period)."""

from __future__ import annotations

import fcntl
import json
import os
from pathlib import Path
from typing import Any, Optional

JOURNAL_FILE = "study.journal"
SQLITE_FILE = "study.db"  # output folders written before the journal


class FlockLock:
    """An exclusive flock(2) on a lock file beside the journal, held for each append. It has the
    two methods JournalFileBackend calls on its lock (Optuna does not export the lock's base class)."""

    def __init__(self, path: Path):
        self._path = path
        self._fd: Optional[int] = None

    def acquire(self) -> bool:
        fd = os.open(self._path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o600)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX)
        except BaseException:
            os.close(fd)
            raise
        self._fd = fd
        return True

    def release(self) -> None:
        if self._fd is not None:
            fd, self._fd = self._fd, None
            fcntl.flock(fd, fcntl.LOCK_UN)
            os.close(fd)


def _journal_backend() -> Any:
    from optuna.storages.journal import JournalFileBackend

    class JournalFile(JournalFileBackend):  # type: ignore[misc]
        """Optuna's file backend, appending without an fsync per operation (see the module); the
        lines are written as Optuna writes them."""

        def __init__(self, path: Path, lock: FlockLock):
            super().__init__(str(path), lock_obj=lock)  # type: ignore[arg-type]
            self._tunesim_path, self._tunesim_lock = path, lock

        def append_logs(self, logs: list[dict[str, Any]]) -> None:
            text = "\n".join(json.dumps(log, separators=(",", ":")) for log in logs) + "\n"
            self._tunesim_lock.acquire()
            try:
                with open(self._tunesim_path, "ab") as f:
                    f.write(text.encode("utf-8"))
            finally:
                self._tunesim_lock.release()

    return JournalFile


def _cut_torn_tail(journal: Path, lock: FlockLock) -> None:
    """Drops an unterminated last line (a crash mid-write) so that the next append starts a line."""
    lock.acquire()
    try:
        with open(journal, "r+b") as f:
            size = f.seek(0, os.SEEK_END)
            if size == 0:
                return
            f.seek(size - 1)
            if f.read(1) == b"\n":
                return
            keep = size
            while keep > 0:
                step = min(65536, keep)
                f.seek(keep - step)
                chunk = f.read(step)
                at = chunk.rfind(b"\n")
                if at >= 0:
                    keep = keep - step + at + 1
                    break
                keep -= step
            f.truncate(keep)
            os.fsync(f.fileno())
    finally:
        lock.release()


def location(out: Path) -> Path:
    """The storage file of an output folder: the journal, or an older folder's study.db."""
    if (out / SQLITE_FILE).exists() and not (out / JOURNAL_FILE).exists():
        return out / SQLITE_FILE
    return out / JOURNAL_FILE


def open_storage(out: Path, *, writer: bool = True) -> Any:
    """The Optuna storage of an output folder (created if missing). writer=True (the driver)
    also repairs a torn last line; readers (tests, tools) leave the file as it is."""
    from optuna.storages import JournalStorage, RDBStorage

    path = location(out)
    if path.name == SQLITE_FILE:
        return RDBStorage(f"sqlite:///{path.resolve()}")
    lock = FlockLock(path.with_name(JOURNAL_FILE + ".lock"))
    if writer and path.exists():
        _cut_torn_tail(path, lock)
    return JournalStorage(_journal_backend()(path, lock))


def sync(out: Path) -> None:
    """Flushes the storage file to the disk (the driver calls it once per batch)."""
    fd = os.open(location(out), os.O_RDONLY | os.O_CLOEXEC)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def dashboard_command(path: Path) -> str:
    """How optuna-dashboard opens a storage file (a journal by its path, SQLite by URL)."""
    return f"optuna-dashboard sqlite:///{path}" if path.name == SQLITE_FILE else f"optuna-dashboard {path}"
