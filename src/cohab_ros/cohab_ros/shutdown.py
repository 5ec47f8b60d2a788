"""How a cohab node process takes SIGINT and SIGTERM: on a thread of its own, once.

Node-side (``run_node`` uses it). With rclpy's signal handlers a node process did not end
cleanly: SIGINT raised KeyboardInterrupt wherever the main thread was (a second SIGINT,
e.g. launch's after the terminal's, escaped the clean-up: exit -2), and the context was shut
down under the node while it still had to stop its threads. ``SignalWatch`` installs
Python handlers that do nothing but let Python write the signal's number to its wakeup
file descriptor (``signal.set_wakeup_fd``), which works whichever thread the signal lands on
(library threads such as OpenBLAS' do not block signals) and while the main thread waits
in the executor; a thread of its own reads it, records the first signal and wakes the
node's executor. The main thread then shuts the node down in order, the context still
valid. Later signals are ignored.
"""

from __future__ import annotations

import signal
import socket
import threading
from collections.abc import Callable

from rclpy.guard_condition import GuardCondition
from rclpy.node import Node

SIGNALS = (signal.SIGINT, signal.SIGTERM)


def _noted(signum: int, frame: object) -> None:
    """The Python-level handler: nothing (Python has written ``signum`` to the wakeup fd)."""


class SignalWatch:
    """SIGINT and SIGTERM taken by a thread; ``received`` names the first one ('' until then).

    Made in the main thread (Python's rule for signal handlers), before the node. Once
    ``attach``-ed to the node, the first signal triggers a guard condition of the node,
    which wakes an executor spinning it, and calls ``interrupt`` from this thread: a search
    running in an executor callback (which the executor cannot leave) ends then; ``close``
    (before the node is destroyed) makes later signals do nothing.
    """

    def __init__(self) -> None:
        self.received = ''
        self._lock = threading.Lock()
        self._closed = False
        self._wake: GuardCondition | None = None
        self._interrupt: Callable[[], None] | None = None
        self._reader, self._writer = socket.socketpair()
        self._writer.setblocking(False)  # Python's handler must never block on it
        for signum in SIGNALS:
            signal.signal(signum, _noted)
        signal.set_wakeup_fd(self._writer.fileno(), warn_on_full_buffer=False)
        self._thread = threading.Thread(target=self._run, name='signals', daemon=True)
        self._thread.start()

    def attach(self, node: Node, interrupt: Callable[[], None] | None = None) -> None:
        """On the first signal: wake executors spinning ``node``, call ``interrupt``."""
        with self._lock:
            self._wake = node.create_guard_condition(lambda: None)
            self._interrupt = interrupt

    def _run(self) -> None:
        while True:
            try:
                data = self._reader.recv(64)
            except OSError:
                return
            if not data:
                return
            with self._lock:
                if self.received or self._closed:
                    continue
                self.received = signal.Signals(data[0]).name
                if self._wake is not None:
                    self._wake.trigger()
                interrupt = self._interrupt
            if interrupt is not None:
                interrupt()

    def close(self) -> None:
        """Let later signals do nothing (the guard condition may go with the node)."""
        with self._lock:
            self._closed = True
