"""Per-goal work of ``costs.ExactCosts`` in parallel (``jobs`` > 1).

One unit of work is ``costs.goal_work`` for one goal: its C* (unless known) and its cost
pair for θ. With the ``fd`` planner every search is a subprocess, so a pool of threads
runs the units in this process. Otherwise the units run in worker processes: one pool
per pool size, shared by every task of the process and started on first use, forked
when the process has a single thread (a CLI) and through a ``forkserver`` otherwise (a
ROS node: forking a process with threads is unsafe). Each
unit carries the task pickled once per ``GoalPool``; a worker unpickles it only when it
changes and keeps its h_max cache for the following units of the same task. Plans and
observations travel as operator numbers (indices in ``task.operators``: a label may name
several variants) and come back as the caller's own operators.

``SearchLimits.stop`` cannot reach a worker process: the caller waits on the units in
steps of POLL_SECONDS and, once it is set, kills the pool's processes (a new pool starts on
the next use) and raises SearchInterruptedError. Threads see it themselves.
"""

from __future__ import annotations

import atexit
import dataclasses
import io
import math
import multiprocessing
import pickle
import threading
import uuid
from collections.abc import Callable, Sequence
from concurrent.futures import (
    BrokenExecutor,
    Executor,
    Future,
    ProcessPoolExecutor,
    ThreadPoolExecutor,
    wait,
)

from cohab_core.search import (
    ObservationMode,
    Observed,
    ObservedLike,
    SearchInterruptedError,
    SearchLimits,
    SearchResult,
)
from cohab_core.task import Goal, GroundTask, Operator

Search = Callable[..., SearchResult]

_POOLS: dict[int, ProcessPoolExecutor] = {}
_WORKER: dict[str, object] = {}
POLL_SECONDS = 0.05
"""How often the caller of worker processes looks at its ``stop`` event."""


def _process_pool(jobs: int) -> ProcessPoolExecutor:
    pool = _POOLS.get(jobs)
    if pool is None:
        method = 'fork' if threading.active_count() == 1 else 'forkserver'
        pool = _POOLS[jobs] = ProcessPoolExecutor(
            jobs, mp_context=multiprocessing.get_context(method))
    return pool


def drop_pool(jobs: int, kill: bool = False) -> None:
    """Forget a broken shared pool (the next use starts a new one); ``kill``: its processes.

    ProcessPoolExecutor has no public way to end busy workers before Python 3.14
    (``kill_workers``): they are killed from its table of processes, ``_processes``. The
    pool's manager thread is then joined (it ends as soon as it sees the dead workers): one
    left running raced the interpreter's exit hook, which wrote to its closed wake-up pipe
    ("Bad file descriptor", a traceback at exit; CPython gh-132969).
    """
    pool = _POOLS.pop(jobs, None)
    if pool is None:
        return
    if kill:
        for process in list((pool._processes or {}).values()):
            process.kill()
    pool.shutdown(wait=True, cancel_futures=True)


@atexit.register
def shutdown_pools() -> None:
    """Stop every shared worker process (also run at exit)."""
    for pool in _POOLS.values():
        pool.shutdown(wait=True, cancel_futures=True)
    _POOLS.clear()


class GoalPool:
    """Runs ``goal_work`` for several goals of one task at once."""

    def __init__(self, task: GroundTask, planner: str, limits: SearchLimits, jobs: int,
                 search: Search | None = None) -> None:
        """``search``: run the units on threads with this search; None: worker processes."""
        self.task = task
        self.planner = planner
        self.limits = limits
        self._sent_limits = dataclasses.replace(limits, stop=None)  # what workers get
        self.jobs = jobs
        self._search = search
        self._threads: Executor | None = None
        self._token = ''
        self._blob = b''
        self._numbers: dict[Operator, int] = {}
        if search is not None:
            self._threads = ThreadPoolExecutor(jobs, thread_name_prefix='cohab-goal')
        else:
            self._token = uuid.uuid4().hex
            self._blob = task_blob(task)
            self._numbers = operator_numbers(task)

    def close(self) -> None:
        """Stop this pool's threads (shared worker processes stay for other tasks)."""
        if self._threads is not None:
            self._threads.shutdown(wait=True, cancel_futures=True)
            self._threads = None

    def run(self, work: Sequence[tuple[Goal, SearchResult | None, object, float, object]],
            observed: tuple[Observed, ...], deadline: float | None = None,
            ) -> list[tuple[SearchResult, object, int, bool]]:
        """(C*, entry, searches, shortened) for each unit of work.

        A unit is (goal, C* or None, θ' entry or None, gap, C(G−θ) found or None), the
        arguments of ``costs.goal_work``; the searches run within ``deadline``
        (``costs.Searcher``).
        """
        from .costs import goal_work

        if self._threads is not None:
            futures = [self._threads.submit(goal_work, self._search, goal, observed, opt, prev,
                                            gap, minus)
                       for goal, opt, prev, gap, minus in work]
            # the caller's search counts itself and records whether it was shortened
            return [(*f.result(), 0, False) for f in futures]
        self.limits.check_stop()
        pool = _process_pool(self.jobs)
        numbers = self._numbers
        key = tuple(_numbers(numbers, ops) for ops in observed)
        futures = [pool.submit(_worker_goal, self._token, self._blob, self.planner,
                               self._sent_limits, goal, key,
                               _encode(numbers, opt, None) if opt is not None else None,
                               _encode_entry(numbers, prev), gap, minus, deadline)
                   for goal, opt, prev, gap, minus in work]
        out = []
        try:
            self._wait(futures)
            for future in futures:
                coded, count, shortened = future.result()
                out.append((*_decode(self.task, coded), count, shortened))
        except BrokenExecutor:
            drop_pool(self.jobs)
            raise
        return out


    def _wait(self, futures: list[Future]) -> None:
        """Until every unit is done; on ``stop``: kill the workers, SearchInterruptedError."""
        pending = set(futures)
        while pending:
            _, pending = wait(pending, timeout=POLL_SECONDS)
            if pending and self.limits.stop is not None and self.limits.stop.is_set():
                drop_pool(self.jobs, kill=True)
                raise SearchInterruptedError


# -- travelling ------------------------------------------------------------------------
class _PlainPickler(pickle.Pickler):
    """Pickles subclasses of str (the parser's tokens, which carry a line) as plain str."""

    def reducer_override(self, obj: object) -> object:
        if isinstance(obj, str) and type(obj) is not str:
            return str, (str(obj),)
        return NotImplemented


def task_blob(task: GroundTask) -> bytes:
    """The task pickled for the workers."""
    out = io.BytesIO()
    _PlainPickler(out, protocol=pickle.HIGHEST_PROTOCOL).dump(task)
    return out.getvalue()


def operator_numbers(task: GroundTask) -> dict[Operator, int]:
    """Each operator's index in ``task.operators`` (how operators travel)."""
    return {op: i for i, op in enumerate(task.operators)}


def _numbers(numbers: dict[Operator, int],
             plan: Sequence[Operator] | None) -> tuple[int, ...] | None:
    return None if plan is None else tuple(numbers[op] for op in plan)


def _ops(task: GroundTask, numbers: tuple[int, ...] | None) -> tuple[Operator, ...] | None:
    return None if numbers is None else tuple(task.operators[i] for i in numbers)


def _encode_entry(numbers: dict[Operator, int], entry: object) -> tuple | None:
    if entry is None:
        return None
    return (entry.pair, _numbers(numbers, entry.plus_plan),  # type: ignore[attr-defined]
            _numbers(numbers, entry.minus_plan))  # type: ignore[attr-defined]


def _encode(numbers: dict[Operator, int], opt: SearchResult, entry: object) -> tuple:
    return (dataclasses.replace(opt, plans=()), tuple(_numbers(numbers, p) for p in opt.plans),
            _encode_entry(numbers, entry))


def _decode_entry(task: GroundTask, coded: tuple | None) -> object:
    from .costs import Entry

    if coded is None:
        return None
    pair, plus_plan, minus_plan = coded
    return Entry(pair, _ops(task, plus_plan), _ops(task, minus_plan))


def _decode(task: GroundTask, coded: tuple) -> tuple[SearchResult, object]:
    opt, plans, entry = coded
    return (dataclasses.replace(opt, plans=tuple(_ops(task, p) for p in plans)),
            _decode_entry(task, entry))


# -- in a worker process ----------------------------------------------------------------
def _worker_goal(token: str, blob: bytes, planner: str, limits: SearchLimits, goal: Goal,
                 observed: tuple[tuple[int, ...], ...], opt: tuple | None,
                 prev: tuple | None, gap: float, minus: tuple[float, bool] | None,
                 deadline: float | None) -> tuple[tuple, int, bool]:
    """``goal_work`` in a worker process: the encoded result, its searches, shortened."""
    from .costs import Searcher, goal_work

    if _WORKER.get('token') != (token, planner, limits):
        task = pickle.loads(blob)
        _WORKER.update(token=(token, planner, limits), task=task,
                       search=Searcher(task, planner, limits), numbers=operator_numbers(task))
    task: GroundTask = _WORKER['task']  # type: ignore[no-redef]
    search: Searcher = _WORKER['search']  # type: ignore[assignment]
    search.deadline, search.shortened = deadline, False  # a monotonic time, shared by processes
    count = 0

    def counted(g: Goal, o: Sequence[ObservedLike], mode: ObservationMode,
                cap: float = math.inf) -> SearchResult:
        nonlocal count
        count += 1
        return search(g, o, mode, cap)

    ops = tuple(_ops(task, o) for o in observed)
    have = None if opt is None else _decode(task, opt)[0]
    before = _decode_entry(task, prev)
    found, entry = goal_work(counted, goal, ops, have, before, gap, minus)
    return _encode(_WORKER['numbers'], found, entry), count, search.shortened


__all__ = ['BrokenExecutor', 'GoalPool', 'drop_pool', 'shutdown_pools']
