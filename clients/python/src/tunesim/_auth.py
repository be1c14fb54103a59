"""Message authentication as the daemon and the ``tunesim`` CLI do it (sim_server/transport/auth.hpp).

Every tunesim message ends with ``int64 auth_counter; int8 auth_tag[32]``, so in its LCM
encoding the counter is the 8 bytes (big-endian) before the last 32 and the tag is the last
32. The tag is HMAC-SHA256 (Python's ``hmac`` / ``hashlib``) of the whole encoding with the
tag bytes zero, keyed by the 32-byte secret in the key file; an all-zero tag means untagged.
"""

from __future__ import annotations

import enum
import errno
import hashlib
import hmac
import os
import pwd
import stat
import threading
import time

KEY_BYTES = 32
TAG_BYTES = 32
TRAILER_BYTES = 8 + TAG_BYTES  # auth_counter + auth_tag
_FINGERPRINT_BYTES = 8  # LCM's type hash precedes every message
_ZERO_TAG = bytes(TAG_BYTES)


class KeyFileError(OSError):
    """The key file is missing, unsafe (mode, owner, symlink) or does not hold a key."""


class AuthCheck(enum.Enum):
    OK = "ok"
    MISSING_TAG = "auth.missing_tag"
    BAD_TAG = "auth.bad_tag"


def default_key_path() -> str:
    """$XDG_CONFIG_HOME/tunesim/key, else $HOME/.config/tunesim/key (home from passwd if unset).

    The same rule as the daemon's and the CLI's ``default_key_path()``; a relative
    XDG_CONFIG_HOME or HOME is ignored, as there.
    """
    xdg = os.environ.get("XDG_CONFIG_HOME", "")
    if xdg.startswith("/"):
        return xdg + "/tunesim/key"
    home = os.environ.get("HOME", "")
    if not home.startswith("/"):
        try:
            home = pwd.getpwuid(os.geteuid()).pw_dir or ""
        except KeyError:
            home = ""
    return home + "/.config/tunesim/key"


def load_key_file(path: str) -> bytes:
    """Reads a key file (64 hex digits, optional newline) with the daemon's checks.

    Refuses a symbolic link, a file that is not regular, owned by another user, or that group
    or other may read or write. Never creates the file: the daemon does on first start.
    """
    if not path or "\0" in path:
        raise KeyFileError("key file path is empty")
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW | os.O_CLOEXEC | os.O_NONBLOCK)
    except FileNotFoundError:
        raise KeyFileError(
            f"no key file at '{path}': tunesim-server creates it on first start on this host; for a "
            "server on another host copy its key file here or pass key_file=PATH (or insecure=True for "
            "a server started with --insecure)") from None
    except OSError as e:
        if e.errno == errno.ELOOP:  # O_NOFOLLOW met a symbolic link
            raise KeyFileError(f"key file '{path}' is a symbolic link: refused (use the file itself with "
                               "key_file=)") from None
        raise KeyFileError(f"key file '{path}': cannot open: {e.strerror}") from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise KeyFileError(f"key file '{path}' is not a regular file: refused")
        if st.st_uid != os.geteuid():
            raise KeyFileError(f"key file '{path}' is owned by uid {st.st_uid}, not by this user "
                               f"(uid {os.geteuid()}): refused")
        if st.st_mode & 0o077:
            raise KeyFileError(f"key file '{path}' has mode {stat.S_IMODE(st.st_mode):04o}: group or other "
                               f"may read or write it, refused (run: chmod 600 '{path}')")
        text = os.read(fd, 130)
    finally:
        os.close(fd)
    text = text.rstrip(b"\r\n")
    try:
        if len(text) != 2 * KEY_BYTES:
            raise ValueError
        return bytes.fromhex(text.decode("ascii"))
    except ValueError:
        raise KeyFileError(f"key file '{path}' does not hold a key: expected 64 hex digits (32 bytes), "
                           f"got {len(text)} characters") from None


class MessageAuth:
    """Signs and verifies encoded messages with one key. Thread-safe (immutable)."""

    def __init__(self, key: bytes):
        if len(key) != KEY_BYTES:
            raise ValueError(f"key is {len(key)} bytes, must be {KEY_BYTES}")
        self._keyed = hmac.new(key, digestmod=hashlib.sha256)

    def _mac(self, data: bytes) -> bytes:
        h = self._keyed.copy()
        h.update(memoryview(data)[:-TAG_BYTES])
        h.update(_ZERO_TAG)
        return h.digest()

    def sign(self, data: bytes, counter: int) -> bytes:
        """The message with ``counter`` and its tag written into the trailer."""
        if len(data) < _FINGERPRINT_BYTES + TRAILER_BYTES:
            raise ValueError(f"message of {len(data)} bytes has no room for an authentication trailer")
        out = bytearray(data)
        out[-TRAILER_BYTES:-TAG_BYTES] = counter.to_bytes(8, "big", signed=True)
        out[-TAG_BYTES:] = self._mac(out)
        return bytes(out)

    def verify(self, data: bytes) -> AuthCheck:
        if len(data) < _FINGERPRINT_BYTES + TRAILER_BYTES:
            return AuthCheck.MISSING_TAG
        tag = bytes(memoryview(data)[-TAG_BYTES:])
        if tag == _ZERO_TAG:
            return AuthCheck.MISSING_TAG
        return AuthCheck.OK if hmac.compare_digest(self._mac(data), tag) else AuthCheck.BAD_TAG


def trailer_counter(data: bytes) -> int:
    """The auth_counter of an encoded message (0 when it is too short to have one)."""
    if len(data) < _FINGERPRINT_BYTES + TRAILER_BYTES:
        return 0
    return int.from_bytes(data[-TRAILER_BYTES:-TAG_BYTES], "big", signed=True)


class AuthCounter:
    """Counters a sender stamps: CLOCK_REALTIME in ns, forced strictly increasing. Thread-safe."""

    def __init__(self) -> None:
        self._last = 0
        self._lock = threading.Lock()

    def next(self) -> int:
        now = time.clock_gettime_ns(time.CLOCK_REALTIME)
        with self._lock:
            self._last = now if now > self._last else self._last + 1
            return self._last
