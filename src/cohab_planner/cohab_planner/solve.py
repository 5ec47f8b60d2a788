"""The planner's entry point: choose the encoding, pass hints, control the solver.

A :class:`Planner` is the planner's state across solves: the state graphs of the tasks it
has seen (a profile update changes only their edge costs). The node owns one; ``solve``
solves once with a fresh one (the ``plan`` CLI). Encodings:

* ``'factored'``: the paper's IP of section 2.4 (:mod:`cohab_planner.factored`);
* ``'stategraph'``: the compact time-expanded state-graph model
  (:mod:`cohab_planner.stategraph`);
* ``'auto'``: the one predicted fastest from the models' sizes (:mod:`cohab_planner.estimate`:
  the state graph while its explored edges stay below the break-even point with the
  factored model); also the factored model, in the time left, when the state graph
  outgrows its bounds while it tracks locks and demands.

The time limit covers the whole solve, model building included: every builder checks one
deadline. A solve that runs out of time without a plan returns the hint's plan, shifted to
the new origin, as FEASIBLE when it is still a plan of the problem (the best one known),
else UNKNOWN with the reason.

Every result carries the real-valued objective split into its terms, the negotiation
requests (section 3.3) and ``origin``, the profiles' origin step it was planned at; a
hint from an earlier origin is shifted by the difference (the executed steps dropped,
NOOPs appended). Goals unreachable within T are an INFEASIBLE result with a reason.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from typing import Any

from cohab_core.errors import OutOfTimeError, PlanningError
from cohab_core.plan import PlanResult

from .cpsat import SolverGroup, solving_in_group
from .deadline import Deadline
from .estimate import Choice, choose, edge_budget
from .factored import solve_factored
from .negotiation import asked_steps, requests
from .oracle import plan_violations
from .problem import PlanningProblem
from .stategraph import OUT_OF_TIME, ModelSize, solve_stategraph, too_large
from .timegraph import MAX_STATES, GraphCache

ENCODINGS = ('auto', 'factored', 'stategraph')


MIN_TIME_LIMIT = 0.01
MAX_TIME_LIMIT = 86_400.0
"""A user's time limit of one solve is in [MIN_TIME_LIMIT, MAX_TIME_LIMIT] s (up to a day):
the ``plan --time-limit`` range (``solve``) and the planner node's ``time_limit`` range.
``Planner.solve`` also takes a shorter one (a deadline passed at once, in tests)."""
MAX_WORKERS = 64
"""The most CP-SAT search workers of one solve (the node parameter's range)."""


class Planner:
    """Solves planning problems, keeping the state graphs of the tasks seen (not thread-safe)."""

    def __init__(self) -> None:
        self.graphs = GraphCache()
        """The state graphs and tracked resources per task, reused by later solves."""
        self.solvers = SolverGroup()
        """The CP-SAT solvers of this planner's solves (``stop`` ends them)."""
        self.last_choice: Choice | None = None
        """What ``auto`` predicted at the last solve (None: an encoding was given)."""
        self.last_work: dict[str, int] = {}
        """What the last solve built, by stage (``Deadline.work``)."""

    def stop(self) -> None:
        """End the running solves and every later one, for good; thread-safe.

        Each returns at once: CP-SAT's best plan so far (FEASIBLE) or UNKNOWN (a model
        being built stops at its next deadline check). For a node shutting down.
        """
        self.solvers.stop()

    @solving_in_group
    def solve(self, problem: PlanningProblem, *, encoding: str = 'auto',
              time_limit: float = 10.0, workers: int = 2, hint: PlanResult | None = None,
              max_states: int = MAX_STATES, reduce_model: bool = True,
              sizes: list[ModelSize] | None = None) -> PlanResult:
        """Solve ``problem`` with the chosen encoding; never raises for an infeasible goal.

        ``hint`` is a previous result (e.g. before a profile update); ``reduce_model`` only
        affects the factored encoding (model reduction of section 2.4, see ``factored``),
        ``sizes`` and ``max_states`` only the state graph (it receives the model's size).
        """
        if encoding not in ENCODINGS:
            raise PlanningError(f'unknown encoding {encoding!r} '
                                f'(known: {", ".join(ENCODINGS)})')
        check_time_limit(time_limit, user=False)
        if not isinstance(workers, int) or not 1 <= workers <= MAX_WORKERS:
            raise PlanningError(f'workers = {workers!r} must be an integer in 1..{MAX_WORKERS}')
        deadline = Deadline.after(time_limit)
        self.solvers.watch(deadline)
        self.last_work = deadline.work
        self.last_choice = None
        plan_hint = shift_hint(problem, hint)
        auto = encoding == 'auto'
        max_edges = None
        if auto:
            try:
                self.last_choice = choose(problem, self.graphs, deadline)
            except OutOfTimeError as stop:
                result = PlanResult('UNKNOWN', seconds=deadline.elapsed(),
                                    horizon=problem.horizon, behaviour=problem.behaviour,
                                    encoding='auto',
                                    reason=f'{OUT_OF_TIME} ({stop.stage}) after '
                                           f'{deadline.elapsed():.3g} s')
                return _complete(problem, _fallback(problem, result, plan_hint))
            encoding = self.last_choice.encoding
            max_edges = edge_budget(problem)  # tracking grows it: re-explored, unexplored
        if encoding == 'stategraph':
            result = solve_stategraph(problem, workers=workers, hint=plan_hint, sizes=sizes,
                                      cache=self.graphs, deadline=deadline,
                                      max_states=max_states, max_edges=max_edges)
            if auto and too_large(result) and deadline.left() > 0:
                # the tracked lock and demand bits outgrew the estimate: the factored model
                result = solve_factored(problem, workers=workers, hint=plan_hint,
                                        reduce_model=reduce_model, deadline=deadline)
                result = replace(result, seconds=deadline.elapsed())
        else:
            result = solve_factored(problem, workers=workers, hint=plan_hint,
                                    reduce_model=reduce_model, deadline=deadline)
        return _complete(problem, _fallback(problem, result, plan_hint))


def solve(problem: PlanningProblem, **options: Any) -> PlanResult:
    """Solve once with a fresh :class:`Planner` (options: those of ``Planner.solve``).

    The ``plan`` CLI's solve: ``time_limit`` (default 10 s) is a user's, in
    [MIN_TIME_LIMIT, MAX_TIME_LIMIT].
    """
    check_time_limit(options.get('time_limit', 10.0))
    return Planner().solve(problem, **options)


def check_time_limit(seconds: float, *, user: bool = True) -> None:
    """PlanningError unless ``seconds`` is a user's time limit, in [MIN, MAX_TIME_LIMIT].

    ``user`` False: any positive one up to ``MAX_TIME_LIMIT`` (``Planner.solve``).
    """
    if user:
        valid, low = MIN_TIME_LIMIT <= seconds <= MAX_TIME_LIMIT, f'[{MIN_TIME_LIMIT:g}'
    else:
        valid, low = 0 < seconds <= MAX_TIME_LIMIT, '(0'
    if not valid:
        raise PlanningError(f'time limit {seconds!r} must be in {low}, {MAX_TIME_LIMIT:g}] '
                            'seconds')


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


def plan_indices(problem: PlanningProblem, steps: Sequence[Any]) -> list[int | None]:
    """A plan's operators as indices of ``problem``'s operators (None = NOOP)."""
    index = {op: k for k, op in enumerate(problem.operators)}
    return [None if op is None else index[op] for op in steps]


def with_plan(problem: PlanningProblem, result: PlanResult,
              plan: Sequence[int | None]) -> PlanResult:
    """``result`` with another valid plan of ``problem``: its steps, objective and requests."""
    ops = problem.operators
    terms = problem.objective(list(plan))
    requests_ = (requests(problem, asked_steps(problem, plan)) if problem.weights.negotiate
                 else ())
    return replace(result, steps=tuple(None if k is None else ops[k] for k in plan),
                   objective=terms['objective'], terms=terms, requests=requests_)


def _fallback(problem: PlanningProblem, result: PlanResult,
              hint: list[int | None] | None) -> PlanResult:
    """An UNKNOWN result with a hint that is still a plan of ``problem``: that plan, FEASIBLE."""
    if result.status != 'UNKNOWN' or hint is None or plan_violations(problem, hint):
        return result
    terms = problem.objective(hint)
    ops = problem.operators
    return replace(result, status='FEASIBLE',
                   steps=tuple(None if k is None else ops[k] for k in hint),
                   objective=terms['objective'], terms=terms,
                   reason=f'{result.reason}; the previous plan, still valid, is kept')


def _complete(problem: PlanningProblem, result: PlanResult) -> PlanResult:
    """Fill in what an encoding may leave out: requests, the profiles' origin."""
    changes: dict[str, Any] = {'origin': problem.profiles.origin_step}
    if result.solved and problem.weights.negotiate and not result.requests:
        plan = [None if op is None else problem.task.operators.index(op)
                for op in result.steps]
        changes['requests'] = requests(problem, asked_steps(problem, plan))
    return replace(result, **changes)
