"""Progress of long work on stderr: one line per stage once a command has run a while.

``Progress(prog)`` is called with the text of each stage as it starts (``human2:
predicting the plans of goal 3 of 4``). Nothing is printed during the first ``after``
seconds, so quick commands stay silent; past them every stage prints
``PROG: TEXT (12.3 s)``, and a stage still running ``every`` seconds after its line
prints it again with ``still``. Used as a context manager, which runs the reminder thread.
"""

from __future__ import annotations

import sys
import threading
import time
from typing import TextIO


class Progress:
    """Stage lines for long work (module docstring)."""

    def __init__(self, prog: str, stream: TextIO | None = None, after: float = 1.0,
                 every: float = 10.0) -> None:
        self.prog = prog
        self.stream = stream
        self.after = after
        self.every = every
        self.start = time.monotonic()
        self._stage = ''
        self._shown = 0.0  # when the current stage was last printed (0: not yet)
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    @property
    def elapsed(self) -> float:
        """Seconds since the command started."""
        return time.monotonic() - self.start

    def __call__(self, text: str) -> None:
        """A new stage starts."""
        with self._lock:
            self._stage, self._shown = text, 0.0
            if self.elapsed >= self.after:
                self._print(text)

    def __enter__(self) -> Progress:
        self._thread = threading.Thread(target=self._remind, name='cohab-progress',
                                        daemon=True)
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join()

    def _print(self, text: str) -> None:
        stream = self.stream if self.stream is not None else sys.stderr
        print(f'{self.prog}: {text} ({self.elapsed:.1f} s)', file=stream, flush=True)
        self._shown = time.monotonic()

    def _remind(self) -> None:
        while not self._stop.wait(min(1.0, self.every)):
            with self._lock:
                if not self._stage or self.elapsed < self.after:
                    continue
                if not self._shown:
                    self._print(self._stage)
                elif time.monotonic() - self._shown >= self.every:
                    self._print(f'still {self._stage}')
