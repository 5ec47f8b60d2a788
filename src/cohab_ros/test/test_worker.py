"""CoalescingWorker (no ROS graph needed) and the parameter helpers of params.py."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Hashable, Iterator
from typing import Any

import pytest
from cohab_core.scenario import resolve
from cohab_ros.lifecycle import CoalescingWorker
from cohab_ros.params import one_of, scenario_problem

USAR = resolve('usar').parent


class Recorder:
    """The work function of a worker under test: records, may block or raise."""

    def __init__(self) -> None:
        self.done: list[tuple[Hashable, Any]] = []
        self.errors: list[str] = []
        self.gate = threading.Event()
        self.gate.set()

    def work(self, key: Hashable, item: Any) -> None:
        self.gate.wait(5.0)
        if item == 'bad':
            raise ValueError('bad item')
        self.done.append((key, item))


def eventually(condition: Callable[[], bool], timeout: float = 5.0) -> bool:
    deadline = time.monotonic() + timeout
    while not condition() and time.monotonic() < deadline:
        time.sleep(0.01)
    return condition()


@pytest.fixture
def worker() -> Iterator[tuple[CoalescingWorker, Recorder]]:
    rec = Recorder()
    w = CoalescingWorker('test', rec.work, lambda key, item: f'item {item!r} of {key!r} failed',
                         rec.errors.append, lambda: 5.0)
    w.start()
    yield w, rec
    w.stop()


def test_items_wait_while_inactive_and_the_newest_per_key_wins(worker) -> None:
    w, rec = worker
    for item in (1, 2, 3):
        w.put(item, key='a')
    w.put('x', key='b')
    time.sleep(0.1)
    assert rec.done == [] and not w.active
    w.set_active(True)
    assert eventually(lambda: len(rec.done) == 2)
    assert rec.done == [('a', 3), ('b', 'x')]  # oldest key first, its newest item


def test_items_put_while_busy_are_coalesced(worker) -> None:
    w, rec = worker
    w.set_active(True)
    rec.gate.clear()
    w.put(1)
    time.sleep(0.1)  # the worker holds item 1 at the gate
    w.put(2)
    w.put(3)
    rec.gate.set()
    assert eventually(lambda: len(rec.done) == 2)
    time.sleep(0.1)
    assert rec.done == [(None, 1), (None, 3)]


def test_the_worker_survives_a_failing_item(worker) -> None:
    w, rec = worker
    w.set_active(True)
    w.put('bad')
    assert eventually(lambda: rec.errors)
    assert rec.errors == ["item 'bad' of None failed: ValueError: bad item"]
    w.put('good')
    assert eventually(lambda: rec.done == [(None, 'good')])


def test_stop_drops_pending_items_and_a_restart_begins_empty(worker) -> None:
    w, rec = worker
    w.put(1)
    w.stop()
    w.stop()  # idempotent
    w.start()
    w.set_active(True)
    w.put(2)
    assert eventually(lambda: rec.done == [(None, 2)])


def test_one_of() -> None:
    assert one_of('fast', ('exact', 'fast')) == ''
    assert one_of('slow', ('exact', 'fast')) == "'slow' is not one of exact, fast"


def test_scenario_problem() -> None:
    assert scenario_problem(str(USAR)) == ''
    assert 'no scenario file or bundled scenario' in scenario_problem('/no/such/place')
    assert 'while configured' in scenario_problem(str(USAR), configured=True)
