"""The planner's entry point: choose the encoding, pass hints, control the solver.

A :class:`Planner` is the planner's state across solves: the state graphs of the tasks it
has seen (a profile update changes only their edge costs). The node owns one; ``solve``
solves once with a fresh one (the ``plan`` CLI). Encodings:

* ``'factored'``: the paper's IP of section 2.4 (:mod:`cohab_planner.factored`);
* ``'stategraph'``: the compact time-expanded state-graph model
  (:mod:`cohab_planner.stategraph`);
* ``'auto'``: the state graph when the robot's reachable composite states number at
  most ``state_limit``, else the factored model; also the factored model, in the time left,
  when the state graph outgrows its bound while it tracks locks and demands.

Every result carries the real-valued objective split into its terms, the negotiation
requests (section 3.3) and ``origin``, the profiles' origin step it was planned at; a
hint from an earlier origin is shifted by the difference (the executed steps dropped,
NOOPs appended). Goals unreachable within T are an INFEASIBLE result with a reason.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import replace
from typing import Any

from cohab_core.errors import PlanningError

from .factored import solve_factored
from .negotiation import asked_steps, requests
from .problem import PlanningProblem
from .result import PlanResult
from .stategraph import ModelSize, solve_stategraph, too_large
from .timegraph import GraphCache, reachable_state_count

ENCODINGS = ('auto', 'factored', 'stategraph')
DEFAULT_STATE_LIMIT = 50_000
"""'auto' switches to the factored encoding above this many composite states."""


class Planner:
    """Solves planning problems, keeping the state graphs of the tasks seen (not thread-safe)."""

    def __init__(self) -> None:
        self.graphs = GraphCache()
        """The state graphs and tracked resources per task, reused by later solves."""

    def solve(self, problem: PlanningProblem, *, encoding: str = 'auto',
              time_limit: float = 10.0, workers: int = 2, hint: PlanResult | None = None,
              state_limit: int = DEFAULT_STATE_LIMIT, reduce_model: bool = True,
              sizes: list[ModelSize] | None = None) -> PlanResult:
        """Solve ``problem`` with the chosen encoding; never raises for an infeasible goal.

        ``hint`` is a previous result (e.g. before a profile update); ``reduce_model`` only
        affects the factored encoding (model reduction of section 2.4, see ``factored``),
        ``sizes`` only the state graph (it receives the model's size).
        """
        if encoding not in ENCODINGS:
            raise PlanningError(f'unknown encoding {encoding!r} '
                                f'(known: {", ".join(ENCODINGS)})')
        if not time_limit > 0:
            raise PlanningError(f'time limit {time_limit!r} must be > 0 seconds')
        if not isinstance(workers, int) or workers < 1:
            raise PlanningError(f'workers = {workers!r} must be an integer >= 1')
        plan_hint = shift_hint(problem, hint)
        auto = encoding == 'auto'
        if auto:
            small = reachable_state_count(problem, state_limit, self.graphs) is not None
            encoding = 'stategraph' if small else 'factored'
        if encoding == 'stategraph':
            start = time.perf_counter()
            result = solve_stategraph(problem, time_limit=time_limit, workers=workers,
                                      hint=plan_hint, sizes=sizes, cache=self.graphs)
            left = time_limit - (time.perf_counter() - start)
            if auto and too_large(result) and left > 0:
                # the tracked lock and demand bits outgrew the estimate: the factored model
                result = solve_factored(problem, time_limit=left, workers=workers,
                                        hint=plan_hint, reduce_model=reduce_model)
                result = replace(result, seconds=time.perf_counter() - start)
        else:
            result = solve_factored(problem, time_limit=time_limit, workers=workers,
                                    hint=plan_hint, reduce_model=reduce_model)
        return _complete(problem, result)


def solve(problem: PlanningProblem, **options: Any) -> PlanResult:
    """Solve once with a fresh :class:`Planner` (options: those of ``Planner.solve``)."""
    return Planner().solve(problem, **options)


def shift_hint(problem: PlanningProblem, hint: PlanResult | None) -> list[int | None] | None:
    """Map the hint's plan to operator indices of ``problem``, aligned with its origin.

    Steps before the new origin were executed and are dropped; missing steps become
    NOOPs; an operator unknown to the problem's task makes the hint useless (None).
    """
    if hint is None or not hint.solved:
        return None
    shift = problem.profiles.origin_step - hint.origin
    if shift < 0:
        return None
    index = {(op.schema, op.args): k for k, op in enumerate(problem.operators)}
    steps: Sequence = hint.steps[shift:]
    out: list[int | None] = []
    for op in steps[:problem.horizon]:
        if op is None:
            out.append(None)
            continue
        k = index.get((op.schema, op.args))
        if k is None:
            return None
        out.append(k)
    return out + [None] * (problem.horizon - len(out))


def _complete(problem: PlanningProblem, result: PlanResult) -> PlanResult:
    """Fill in what an encoding may leave out: requests, the profiles' origin."""
    changes: dict[str, Any] = {'origin': problem.profiles.origin_step}
    if result.solved and problem.weights.negotiate and not result.requests:
        plan = [None if op is None else problem.task.operators.index(op)
                for op in result.steps]
        changes['requests'] = requests(problem, asked_steps(problem, plan))
    return replace(result, **changes)
