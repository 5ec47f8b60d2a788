"""The belief node's intake: every item handled once, in order; a full queue waits, then drops."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

from cohab_belief.intake import Intake


def until(condition: Callable[[], bool]) -> None:
    """Wait (30 s at most) until the condition holds."""
    deadline = time.monotonic() + 30.0
    while not condition():
        assert time.monotonic() < deadline, 'not reached'
        time.sleep(0.005)


class Recorder:
    """handle/flush callbacks that record what they got; handle can be held up."""

    def __init__(self) -> None:
        self.items: list[int] = []
        self.batches = 0
        self.flushes = 0
        self.errors: list[str] = []
        self.gate = threading.Event()
        self.gate.set()
        self.done = threading.Condition()

    def handle(self, batch: list[int]) -> bool:
        self.gate.wait()
        if -1 in batch:
            raise ValueError('a bad item')
        with self.done:
            self.items.extend(batch)
            self.batches += 1
            self.done.notify_all()
        return True

    def flush(self) -> None:
        with self.done:
            self.flushes += 1
            self.done.notify_all()

    def wait_for(self, n: int) -> None:
        with self.done:
            assert self.done.wait_for(lambda: len(self.items) >= n and self.flushes, 30.0)


def make(recorder: Recorder, capacity: int = 100) -> Intake[int]:
    intake = Intake('test_intake', recorder.handle, recorder.flush, recorder.errors.append,
                    capacity)
    intake.start()
    return intake


def test_every_item_is_handled_once_in_order_and_flushed() -> None:
    recorder = Recorder()
    intake = make(recorder, capacity=10_000)
    try:
        recorder.gate.clear()  # the first batch waits: the rest queue up behind it
        assert all(intake.put(i) for i in range(5000))
        recorder.gate.set()
        recorder.wait_for(5000)
        assert recorder.items == list(range(5000))
        assert recorder.batches < 5000  # batched
        until(lambda: intake.idle)
        assert recorder.flushes >= 1 and intake.dropped == 0
    finally:
        intake.stop()


def test_a_full_intake_waits_then_drops_and_counts() -> None:
    recorder = Recorder()
    recorder.gate.clear()
    intake = make(recorder, capacity=2)
    try:
        assert intake.put(0)
        until(lambda: len(intake) == 0)  # the worker took 0 and waits at the gate
        assert intake.put(1) and intake.put(2)
        assert not intake.put(3, timeout=0.05)
        assert not intake.put(4, waiting=lambda: False)
        assert intake.dropped == 2
        recorder.gate.set()
        recorder.wait_for(3)
        assert recorder.items == [0, 1, 2]
    finally:
        intake.stop()


def test_the_worker_survives_a_failing_batch() -> None:
    recorder = Recorder()
    intake = make(recorder)
    try:
        intake.put(-1)
        until(lambda: intake.idle)
        intake.put(7)
        recorder.wait_for(1)
        assert recorder.items == [7]
        assert recorder.errors and 'ValueError: a bad item' in recorder.errors[0]
    finally:
        intake.stop()


def test_stop_drops_what_is_queued() -> None:
    recorder = Recorder()
    recorder.gate.clear()
    intake = make(recorder)
    intake.put(0)
    until(lambda: len(intake) == 0)  # the worker took 0 and waits at the gate
    intake.put(1)
    intake.put(2)
    assert intake.stop(timeout=0.01) == 2
    recorder.gate.set()
    assert not intake.put(3)
    until(lambda: recorder.items == [0])
