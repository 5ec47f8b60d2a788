"""The planner's entry point: choose the encoding, pass hints, control the solver.

``solve`` is what the node and the ``plan`` CLI call. Encodings:

* ``'factored'``: the paper's IP of section 2.4 (:mod:`cohab_planner.factored`);
* ``'stategraph'``: the compact time-expanded state-graph model
  (:mod:`cohab_planner.stategraph`);
* ``'auto'``: the state graph when the robot's reachable composite states number at
  most ``state_limit``, else the factored model (also when ``stategraph`` is missing).

Every result carries the real-valued objective split into its terms, the negotiation
requests (section 3.3) and ``origin``, the profiles' origin step it was planned at; a
hint from an earlier origin is shifted by the difference (the executed steps dropped,
NOOPs appended). Goals unreachable within T are an INFEASIBLE result with a reason.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from typing import Any

from .errors import PlanningError
from .negotiation import asked_steps, requests, without_negotiation
from .problem import PlanningProblem
from .result import PlanResult

ENCODINGS = ('auto', 'factored', 'stategraph')
DEFAULT_STATE_LIMIT = 50_000
"""'auto' switches to the factored encoding above this many composite states."""


def solve(problem: PlanningProblem, *, encoding: str = 'auto', time_limit: float = 10.0,
          workers: int = 2, hint: PlanResult | None = None,
          state_limit: int = DEFAULT_STATE_LIMIT, reduce_model: bool = True) -> PlanResult:
    """Solve ``problem`` with the chosen encoding; never raises for an infeasible goal.

    ``hint`` is a previous result (e.g. before a profile update); ``reduce_model`` only
    affects the factored encoding (model reduction of section 2.4, see ``factored``).
    """
    if encoding not in ENCODINGS:
        raise PlanningError(f'unknown encoding {encoding!r} (known: {", ".join(ENCODINGS)})')
    if not time_limit > 0:
        raise PlanningError(f'time limit {time_limit!r} must be > 0 seconds')
    if not isinstance(workers, int) or workers < 1:
        raise PlanningError(f'workers = {workers!r} must be an integer >= 1')
    origin = problem.profiles.origin_step
    plan_hint = shift_hint(problem, hint)
    stategraph = _stategraph() if encoding != 'factored' else None
    if encoding == 'stategraph' and stategraph is None:
        raise PlanningError('the stategraph encoding is not available')
    if stategraph is not None and encoding == 'auto':
        if stategraph.reachable_state_count(problem, state_limit) is None:
            stategraph = None
    if stategraph is not None:
        hint_result = None
        if plan_hint is not None:
            hint_result = replace(hint, steps=tuple(
                None if k is None else problem.operators[k] for k in plan_hint),
                horizon=problem.horizon)
        result = stategraph.solve_stategraph(problem, time_limit=time_limit, workers=workers,
                                             hint=hint_result)
    else:
        from .factored import solve_factored

        result = solve_factored(problem, time_limit=time_limit, workers=workers,
                                hint=plan_hint, reduce_model=reduce_model)
    return _complete(problem, result, origin)


def fallback(problem: PlanningProblem, **options: Any) -> PlanResult:
    """Re-solve as compromise when the human refuses the negotiation (section 3.3)."""
    return solve(without_negotiation(problem), **options)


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


def _stategraph() -> Any:
    """Import the state-graph module lazily; None if it is missing."""
    try:
        from . import stategraph
    except ImportError:
        return None
    return stategraph


def _complete(problem: PlanningProblem, result: PlanResult, origin: int) -> PlanResult:
    """Fill in what an encoding may leave out: requests, the origin."""
    changes: dict[str, Any] = {'origin': origin}
    if result.solved and problem.weights.negotiate and not result.requests:
        plan = [None if op is None else problem.task.operators.index(op)
                for op in result.steps]
        changes['requests'] = requests(problem, asked_steps(problem, plan))
    return replace(result, **changes)
