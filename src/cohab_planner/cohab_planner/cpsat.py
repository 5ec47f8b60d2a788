"""The CP-SAT solvers of the encodings: stoppable from another thread, SIGINT left alone.

The encodings create their solver with :func:`new_solver` instead of
``cp_model.CpSolver()``. Inside a :meth:`SolverGroup.solving` block (``Planner.solve``)
the solver belongs to that group: :meth:`SolverGroup.stop`, from any thread, ends its
search at once (CP-SAT returns the best plan found, FEASIBLE, or UNKNOWN), and the search
of every solver of the group that starts later. A solve's
:class:`~cohab_planner.deadline.Deadline` given to :meth:`SolverGroup.watch` passes at
``stop``, so a model being built stops at its next check.

No solver catches SIGINT (``catch_sigint_signal`` off). OR-tools' handler, installed for
each search, aborted a node process on a SIGINT during a search on a worker thread
(``std::bad_function_call``) and left SIGINT at its default action after every search, so
that a Ctrl-C between two searches killed the process (exit -2) instead of reaching its own
handling. On the main thread (a CLI) the search runs on a helper thread while the main
thread waits: a Ctrl-C raises KeyboardInterrupt there at once, which halts the search,
waits for it to end and propagates.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from functools import wraps
from typing import Any, TypeVar

from ortools.sat.python import cp_model

from .deadline import Deadline

_GROUP: ContextVar[SolverGroup | None] = ContextVar('cohab_planner_solver_group',
                                                    default=None)
_WATCHED: ContextVar[list[int]] = ContextVar('cohab_planner_watched_deadlines')
F = TypeVar('F', bound=Callable[..., Any])
JOIN_POLL = 0.05
"""Seconds between two looks of the main thread at a search on its helper thread."""


class SolverGroup:
    """The solvers searching for one owner (a Planner); ``stop`` ends them for good."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._searching: set[_Solver] = set()
        self._deadlines: dict[int, Deadline] = {}  # id -> deadline of a running solve
        self._stopped = False

    @property
    def stopped(self) -> bool:
        """Whether ``stop`` was called."""
        return self._stopped

    @property
    def searching(self) -> int:
        """How many solvers of the group are searching now."""
        with self._lock:
            return len(self._searching)

    def stop(self) -> None:
        """End every search of the group, running or to come; thread-safe, idempotent."""
        with self._lock:
            self._stopped = True
            searching = list(self._searching)
            for deadline in self._deadlines.values():
                deadline.at = -math.inf
        for solver in searching:
            solver.halt()

    def watch(self, deadline: Deadline) -> None:
        """Make ``deadline`` pass at ``stop`` (at once if stopped) until the block ends."""
        watched = _WATCHED.get(None)
        if watched is None:
            raise RuntimeError('SolverGroup.watch outside a solving() block')
        with self._lock:
            if self._stopped:
                deadline.at = -math.inf
            self._deadlines[id(deadline)] = deadline
            watched.append(id(deadline))

    @contextmanager
    def solving(self) -> Iterator[None]:
        """Solvers made by ``new_solver`` in this block (this thread) belong to the group."""
        token, watched = _GROUP.set(self), _WATCHED.set([])
        try:
            yield
        finally:
            with self._lock:
                for key in _WATCHED.get():
                    self._deadlines.pop(key, None)
            _WATCHED.reset(watched)
            _GROUP.reset(token)

    @contextmanager
    def _searching_with(self, solver: _Solver) -> Iterator[None]:
        with self._lock:
            self._searching.add(solver)
            if self._stopped:
                solver.parameters.max_time_in_seconds = 0.0
        try:
            yield
        finally:
            with self._lock:
                self._searching.discard(solver)


def solving_in_group(method: F) -> F:
    """Decorate a method of an object with a ``solvers`` SolverGroup: run it in ``solving``."""
    @wraps(method)
    def wrapper(self: Any, *args: Any, **kwargs: Any) -> Any:
        with self.solvers.solving():
            return method(self, *args, **kwargs)
    return wrapper  # type: ignore[return-value]


class _Solver(cp_model.CpSolver):
    """A CpSolver that leaves SIGINT alone and that its group (if any) can halt."""

    def __init__(self, group: SolverGroup | None = None) -> None:
        super().__init__()
        self._group = group
        self.parameters.catch_sigint_signal = False

    def halt(self) -> None:
        """End the search now, or as soon as it starts.

        ``CpSolver.solve`` creates its search, then hands it the parameters, then runs it;
        ``stop_search`` reaches only a created search. The time limit goes to 0 first, so a
        search created after ``stop_search`` looked gets a time limit of 0 with its
        parameters.
        """
        self.parameters.max_time_in_seconds = 0.0
        self.stop_search()

    def solve(self, model: cp_model.CpModel,
              solution_callback: cp_model.CpSolverSolutionCallback | None = None) -> Any:
        """CP-SAT's solve, stoppable by the group (at once when it is stopped already)."""
        def search() -> Any:
            return cp_model.CpSolver.solve(self, model, solution_callback)
        if self._group is None:
            return self._interruptible(search)
        with self._group._searching_with(self):
            return self._interruptible(search)

    def _interruptible(self, search: Callable[[], Any]) -> Any:
        """``search()``; on the main thread, run by a helper thread (module docstring)."""
        if threading.current_thread() is not threading.main_thread():
            return search()
        out: dict[str, Any] = {}
        ended = threading.Event()

        def run() -> None:
            try:
                out['result'] = search()
            except BaseException as err:  # re-raised on the main thread
                out['error'] = err
            finally:
                ended.set()

        helper = threading.Thread(target=run, name='cohab-cpsat-search')
        helper.start()
        try:  # an Event, not Thread.join: a join cut short by Ctrl-C broke the exit (abort)
            while not ended.wait(JOIN_POLL):
                pass
        except KeyboardInterrupt:
            self.halt()
            ended.wait()
            raise
        finally:
            if ended.is_set():
                helper.join()
        if 'error' in out:
            raise out['error']
        return out['result']


def new_solver() -> cp_model.CpSolver:
    """A CpSolver of the current SolverGroup, if any (module docstring)."""
    return _Solver(_GROUP.get())
