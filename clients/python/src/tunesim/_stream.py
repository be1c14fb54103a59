"""What the daemon publishes, delivered to callbacks (``Client.on_state`` ...) and iterators
(``Client.states``)."""

from __future__ import annotations

import collections
from typing import TYPE_CHECKING, Callable, Iterator, Optional

from ._results import RequestTimeout, TunesimError
from ._state import State

if TYPE_CHECKING:
    from .client import Client


class Subscription:
    """A callback registered with :meth:`Client.on_state` (or on_status, on_tuning, on_events)
    for one channel; :meth:`cancel` removes it."""

    def __init__(self, client: "Client", channel: str, callback: Callable):
        self._client = client
        self.channel = channel
        self.callback = callback

    def cancel(self) -> None:
        self._client._remove_callback(self)

    def __enter__(self) -> "Subscription":
        return self

    def __exit__(self, *exc) -> None:
        self.cancel()


class StateStream:
    """Every STATE received after it was opened, oldest first (:meth:`Client.states`).

    Iterating blocks up to ``timeout_s`` per STATE and raises :class:`RequestTimeout` when none
    comes. At most ``max_queue`` wait; older ones are dropped and counted in ``dropped``.
    """

    def __init__(self, client: "Client", max_queue: int, timeout_s: float):
        if max_queue < 1:
            raise ValueError(f"max_queue = {max_queue} out of range [1, inf)")
        self._client = client
        self._queue: collections.deque = collections.deque()
        self._max_queue = max_queue
        self._timeout_s = timeout_s
        self.dropped = 0
        self._closed = False

    def _push(self, msg) -> None:  # the client's lock is held
        if len(self._queue) >= self._max_queue:
            self._queue.popleft()
            self.dropped += 1
        self._queue.append(msg)

    def get(self, timeout_s: Optional[float] = None) -> State:
        """The oldest STATE not yet taken, waiting up to ``timeout_s`` for one."""
        timeout_s = self._timeout_s if timeout_s is None else timeout_s
        c = self._client
        with c._cond:
            if not c._cond.wait_for(lambda: self._queue or self._closed or c._closed, timeout_s):
                raise RequestTimeout(c._timeout_text(
                    f"timeout: no STATE on {c.channel('STATE')} within {timeout_s:g} s"))
            if not self._queue:
                raise TunesimError("state stream is closed")
            msg = self._queue.popleft()
        return State(msg)

    def __iter__(self) -> Iterator[State]:
        return self

    def __next__(self) -> State:
        if self._closed:
            raise StopIteration
        return self.get()

    def close(self) -> None:
        self._closed = True
        self._client._remove_stream(self)

    def __enter__(self) -> "StateStream":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
