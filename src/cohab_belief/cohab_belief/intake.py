"""A bounded FIFO between a subscription callback and one worker thread draining it in batches.

ROS-free: the belief node puts every well-formed observation here from its executor thread;
the worker applies everything queued at once (``handle``) and then publishes one belief
(``flush``). A flush costs time that grows with the belief, and while it runs (holding the
GIL in rclpy's message conversion) the executor takes few messages: so the worker flushes at
most half of the time, waiting after a flush as long as it took (applying what arrives
meanwhile) before the next. One observation now and then is flushed at once.

Nothing is dropped while the worker keeps up; when the queue is full ``put`` waits for room
(the executor stops taking messages, so the subscription's reliable keep-all history pushes
back on the publisher) and gives up only after ``timeout`` seconds or when ``waiting`` says
to, which is counted in ``dropped``.
"""

from __future__ import annotations

import threading
import time
from collections import deque
from collections.abc import Callable
from typing import Generic, TypeVar

T = TypeVar('T')

CAPACITY = 10_000
"""Items the queue holds at most."""

PUT_TIMEOUT = 10.0
"""Seconds ``put`` waits for room before the item is dropped."""


class Intake(Generic[T]):
    """Items in arrival order, handed to ``handle`` in batches by one worker thread.

    ``handle(batch)`` gets everything queued when the worker wakes (at least one item, at
    most ``capacity``) and says whether it changed something to flush; ``flush()`` runs
    after one or more such batches, paced as the module docstring says. An exception of
    either is logged (``log_error``) and the worker goes on: it must survive any input.
    """

    def __init__(self, name: str, handle: Callable[[list[T]], bool], flush: Callable[[], None],
                 log_error: Callable[[str], object], capacity: int = CAPACITY) -> None:
        if capacity < 1:
            raise ValueError(f'capacity must be >= 1, got {capacity}')
        self.name = name
        self.capacity = capacity
        self.dropped = 0
        self._handle = handle
        self._flush = flush
        self._log_error = log_error
        self._items: deque[T] = deque()
        self._cond = threading.Condition()
        self._busy = False
        self._stop = False
        self._thread: threading.Thread | None = None

    def __len__(self) -> int:
        with self._cond:
            return len(self._items)

    @property
    def idle(self) -> bool:
        """Whether nothing is queued nor being handled."""
        with self._cond:
            return not self._items and not self._busy

    def start(self) -> None:
        """Start the worker thread."""
        with self._cond:
            self._stop = False
        self._thread = threading.Thread(target=self._run, name=self.name, daemon=True)
        self._thread.start()

    def stop(self, timeout: float = 30.0) -> int:
        """End the worker after the batch at hand; drop what is queued and return how many."""
        with self._cond:
            self._stop = True
            left = len(self._items)
            self._items.clear()
            self._cond.notify_all()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout)
        self._thread = None
        return left

    def clear(self) -> int:
        """Drop what is queued (not the batch at hand); return how many."""
        with self._cond:
            left = len(self._items)
            self._items.clear()
            self._cond.notify_all()
            return left

    def put(self, item: T, timeout: float = PUT_TIMEOUT,
            waiting: Callable[[], bool] = lambda: True) -> bool:
        """Queue an item, waiting while the queue is full; False (counted) if it was dropped.

        The wait ends after ``timeout`` seconds, when the intake stops, or when ``waiting()``
        (asked every 0.1 s) is false, e.g. because the process shuts down.
        """
        deadline = time.monotonic() + timeout
        with self._cond:
            while len(self._items) >= self.capacity and not self._stop:
                left = deadline - time.monotonic()
                if left <= 0 or not waiting():
                    break
                self._cond.wait(min(left, 0.1))
            if self._stop or len(self._items) >= self.capacity:
                self.dropped += 1
                return False
            self._items.append(item)
            self._cond.notify_all()
            return True

    def _run(self) -> None:
        dirty = False
        next_flush = 0.0  # time.monotonic() before which no flush starts
        while True:
            with self._cond:
                if dirty:
                    self._cond.wait_for(lambda: self._stop or self._items,
                                        max(0.0, next_flush - time.monotonic()))
                else:
                    self._cond.wait_for(lambda: self._stop or self._items)
                if self._stop:
                    return
                batch = list(self._items)
                self._items.clear()
                self._busy = True
                self._cond.notify_all()
            try:
                if batch:
                    dirty = bool(self._guarded(f'{len(batch)} items', self._handle, batch)) \
                        or dirty
                if dirty and time.monotonic() >= next_flush:
                    start = time.monotonic()
                    self._guarded('flush', self._flush)
                    dirty = False
                    end = time.monotonic()
                    next_flush = end + (end - start)
            finally:
                with self._cond:
                    self._busy = False

    def _guarded(self, what: str, work: Callable[..., object], *args: object) -> object:
        """``work(*args)``; an exception is logged and gives None."""
        try:
            return work(*args)
        except Exception as err:  # noqa: BLE001 - the worker must survive any input
            self._log_error(f'{self.name}: {what}: {type(err).__name__}: {err}')
            return None
