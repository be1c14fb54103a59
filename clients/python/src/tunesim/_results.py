"""What ``tunesim.Client`` returns and raises."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Optional

import numpy as np


class TunesimError(Exception):
    """Base of the errors the client raises."""


class RequestTimeout(TunesimError, TimeoutError):
    """No answer within the timeout; the message names the request, the wait and the endpoint."""


class AuthenticationError(TunesimError):
    """Answers arrived but none had a valid authentication tag (a forged server, or another key)."""


class RequestError(TunesimError):
    """The server answered ok = false; ``error`` is its message (it names field, value, range)."""

    def __init__(self, what: str, error: str, reply: Any = None):
        super().__init__(f"{what}: server refused: {error}")
        self.what = what
        self.error = error
        self.reply = reply


@dataclass
class Reply:
    """A REPLY: ``payload`` is payload_json parsed (None when it is not JSON); ``tick`` the world
    tick when the request was applied (STEP: after the steps); ``attempts`` the sends (1 = no
    retry); ``latency_ms`` from the first send to the reply."""

    ok: bool
    kind: int
    error: str
    tick: int
    payload: Any
    payload_text: str
    request_id: int
    attempts: int
    latency_ms: float


@dataclass
class Ack:
    """An INPUT_ACK. ``applied_tick`` is the tick whose update applied the input (-1: applied,
    tick unknown, when only the answer to a resend arrived); None when not waited for."""

    seq: int
    applied_tick: Optional[int]
    attempts: int
    latency_ms: float


@dataclass
class Frame:
    """A rendered frame: ``image`` is (height, width, 3) uint8 RGB, rows top to bottom; ``png``
    the PNG file bytes (None for a raw RGBA frame); ``crc_failures`` copies discarded because
    their size or CRC-32 did not match."""

    image: np.ndarray
    tick: int
    width: int
    height: int
    render_ms: float
    png: Optional[bytes]
    attempts: int
    crc_failures: int
    latency_ms: float
