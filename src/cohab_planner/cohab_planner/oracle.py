"""An exact, solver-free reference: dynamic programming over the time-expanded state space.

Section 2.4's integer program, read with the semantics fixed in ``problem.py``, is a
shortest-path problem over composite states ``(y, g, L, D)`` and steps t = 0..T:

* ``y`` the robot's full state (ξ fluents start false (2) and track only the robot's own
  changes, e.g. where it dropped a medkit);
* ``g`` one bit per resource λ, updated by (10) from Ω^+_λ / Ω^-_λ;
* ``L`` the resources locked so far, so that (9) allows each lock once;
* ``D`` the ξ fluents demanded so far, which (5a) requires at T when negotiating.

Step t applies one operator (or NOOP): non-ξ preconditions (4) are read in ``y``, ξ
preconditions are demands (5) allowed by (11) against ``G^f(t-1)``; a step where a
zero-conflict source uses λ forbids ``g_{λ,t} = 1``. The step's cost is
``k1 C_a - Σ_f (k3 G^f(t-1) - c_h) + Σ_λ g_{λ,t} c_λ(t)`` with ``c_λ(t) = k2 G^λ(t)``, or
``min(k2, k4) G^λ(t)`` when negotiating (H = 0 where the robot holds λ iff k4 < k2).
The goal (3) and (5a) are checked at T. No projection, no relaxation, no CP-SAT: this
module exists to check the encodings, so it is deliberately plain.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from cohab_core.errors import PlanningError
from cohab_core.task import GroundTask, Operator
from cohab_core.transition import NOOP
from cohab_core.validate import validate_plan

from .problem import PlanningProblem

Key = tuple[int, int, int, int]
"""A composite state (y, g, L, D) as bit sets."""


@dataclass(frozen=True)
class OracleResult:
    """The exact optimum of a problem, an optimal plan, and how much was searched."""

    feasible: bool
    objective: float = math.nan
    plan: tuple[int | None, ...] = ()
    terms: dict[str, float] = field(default_factory=dict)
    states: int = 0
    """Number of (composite state, step) pairs visited."""


def solve_oracle(problem: PlanningProblem, max_states: int = 2_000_000) -> OracleResult:
    """Minimise ``problem.objective`` exactly by forward DP over (y, g, L, D) x step.

    Raises PlanningError when more than ``max_states`` (state, step) pairs are visited.
    """
    task, w, n_steps = problem.task, problem.weights, problem.horizon
    ops = task.operators
    masks = task.goal_masks()
    if masks is None:
        return OracleResult(False)
    goal_pos, goal_neg = masks
    xi_mask = problem.xi_mask
    lams = sorted(problem.usage_atom)
    bit = {lam: 1 << j for j, lam in enumerate(lams)}
    rate = w.k4 if w.asking_pays else w.k2

    def hold(g: int, t: int) -> float:
        return sum(rate * problem.usage[lam][t] for lam in lams if g & bit[lam])

    def forbidden(g: int, t: int) -> bool:
        return any(g & bit[lam] and t in problem.forbidden[lam] for lam in lams)

    # Per operator: y-preconditions (non-ξ), locks and frees by λ bit, demand bits.
    pre_y = [op.pre_mask & ~xi_mask for op in ops]
    locks = [sum(bit[lam] for lam in lams if k in problem.lock[lam]) for k in range(len(ops))]
    frees = [sum(bit[lam] for lam in lams if k in problem.free[lam]) for k in range(len(ops))]
    demand_bits = [sum(1 << i for i in problem.demands(k)) for k in range(len(ops))]

    y0 = task.init & ~xi_mask
    g0 = sum(bit[lam] for lam in lams if task.init >> problem.usage_atom[lam] & 1)
    if forbidden(g0, 0):
        return OracleResult(False, states=1)
    start: Key = (y0, g0, 0, 0)
    # layers[t][key] = (cost, parent key, operator index or None)
    layers: list[dict[Key, tuple[float, Key | None, int | None]]] = [{start: (0.0, None, None)}]
    visited = 1
    for t in range(1, n_steps + 1):
        nxt: dict[Key, tuple[float, Key | None, int | None]] = {}

        def relax(key: Key, cost: float, parent: Key, k: int | None,
                  _nxt: dict = nxt) -> None:
            old = _nxt.get(key)
            if old is None or cost < old[0]:
                _nxt[key] = (cost, parent, k)

        allowed = [problem.allowed(k, t) for k in range(len(ops))]
        for key, (cost, _, _) in layers[t - 1].items():
            y, g, locked, demanded = key
            if not forbidden(g, t):
                relax(key, cost + hold(g, t), key, None)
            for k, op in enumerate(ops):
                if not allowed[k] or y & pre_y[k] != pre_y[k] or y & op.neg_mask:
                    continue
                if locks[k] & locked:
                    continue  # (9)
                y2 = (y & ~op.del_mask) | op.add_mask
                g2 = (g & ~frees[k]) | locks[k]  # (10)
                if forbidden(g2, t):
                    continue
                d2 = demanded | demand_bits[k] if w.negotiate else demanded
                step = (w.k1 * op.cost + w.placed_cost * problem.placed_steps(k, t)
                        - sum(w.demand_reward(problem.fluent[i][t - 1])
                              for i in problem.demands(k))
                        + hold(g2, t))
                relax((y2, g2, locked | locks[k], d2), cost + step, key, k)
        visited += len(nxt)
        if visited > max_states:
            raise PlanningError(f'oracle: more than {max_states} (state, step) pairs')
        layers.append(nxt)

    best: Key | None = None
    for key, (cost, _, _) in layers[n_steps].items():
        y, _, _, demanded = key
        if y & goal_pos != goal_pos or y & goal_neg or demanded & ~y:  # (3), (5a)
            continue
        if best is None or cost < layers[n_steps][best][0]:
            best = key
    if best is None:
        return OracleResult(False, states=visited)
    value = layers[n_steps][best][0]
    plan: list[int | None] = []
    key = best
    for t in range(n_steps, 0, -1):
        _, parent, k = layers[t][key]
        plan.append(k)
        key = parent
    plan.reverse()
    terms = problem.objective(plan)
    if abs(terms['objective'] - value) > 1e-6 * max(1.0, abs(value)):
        raise PlanningError(f'oracle: DP value {value} != objective {terms["objective"]}')
    return OracleResult(True, value, tuple(plan), terms, visited)


def plan_violations(problem: PlanningProblem, plan: list[int | None]) -> list[str]:
    """Why a plan is not a solution of ``problem`` (empty if it is one).

    Non-ξ preconditions (4) and the goal (3) are checked by the foundation's validator on
    the robot's model without ξ preconditions and with y_{f,0} = 0 for f ∈ ξ (2); then
    (11) for every demand, (9), the zero-conflict steps and, when negotiating, (5a).
    """
    task, n_steps = problem.task, problem.horizon
    if len(plan) != n_steps:
        return [f'plan has {len(plan)} steps, horizon is {n_steps}']
    stripped = tuple(Operator.make(op.schema, op.args, op.cost, op.pre - problem.xi.keys(),
                                   op.pre_neg, op.add, op.delete) for op in task.operators)
    model = GroundTask(task.facts, stripped, task.init & ~problem.xi_mask, task.goal, task.objects,
                       task.static, task.name)
    out = []
    check = validate_plan(model, [NOOP if k is None else stripped[k] for k in plan])
    if not check:
        out.append(check.message)
    locks: dict[str, int] = {}
    demanded: set[int] = set()
    for t, (k, held) in enumerate(zip([None, *plan], problem.held(plan), strict=True)):
        if k is not None:
            if not problem.allowed(k, t):
                out.append(f'step {t}: {task.operators[k].label} demands a fluent with '
                           f'G^f({t - 1}) < epsilon (11)')
            demanded |= problem.demands(k)
            for lam in problem.usage_atom:
                if k in problem.lock[lam]:
                    locks[lam] = locks.get(lam, 0) + 1
        out += [f'step {t}: holds {lam} at a zero-conflict step' for lam in held
                if t in problem.forbidden[lam]]
    out += [f'{lam} locked {n} times (9)' for lam, n in locks.items() if n > 1]
    if problem.weights.negotiate:
        out += [f'{task.facts[i]} demanded but not restored at T (5a)' for i in sorted(demanded)
                if not check.final_state >> i & 1]
    return out
