"""The paper's factored CP-SAT encoding of section 2.4 (with section 3.3's negotiation).

Variables: x_{a,t} (13) for every operator and NOOP (cost 0) at steps t = 1..T, y_{f,t}
(12) for the robot's fluents at t = 0..T, g_{λ,t} (14) the robot's own usage of λ,
h_{f,t} (15) its demands on the world, and, when negotiating, n_{λ,t} with
H^λ(t) = G^λ(t) (1 - n_{λ,t}) ((16), (17)). The semantics are those of
:mod:`cohab_planner.problem`; where the paper's formulation is loose this module fixes it:

* Frame axiom: y_{f,t} >= y_{f,t-1} - Σ_{a ∈ del(f)} x_{a,t}, and the add effect
  y_{f,t} >= x_{a,t} for a ∈ add(f). (6) and (7) only bound y from above: without these
  the solver lets "holding mk1" lapse with no drop action and the conflict vanishes.
* Negative preconditions (STRIPS with ``:negative-preconditions``):
  x_{a,t} <= 1 - y_{f,t-1}; negative goals y_{f,T} = 0.
* (10) is the product of x and g; with exactly one action a step (8) it is encoded
  exactly by four linear inequalities over booleans (no big-M): g_t >= L_t,
  g_t <= 1 - F_t, g_t >= g_{t-1} - L_t - F_t, g_t <= g_{t-1} + L_t, where
  L_t = Σ_{Ω^+_λ} x_{a,t} and F_t = Σ_{Ω^-_λ} x_{a,t}. g is indexed by resource.
* (11) is read as "h_{f,t} = 1 ⇒ G^f(t) >= ε": h_{f,t} = 0 where G^f(t) < ε.
* ξ preconditions are demands (5) read against the world, never against y; y_{f,0} = 0
  for f ∈ ξ (2) and y tracks only what the robot itself does to ξ fluents.
* Negotiation: H^λ(t) ∈ {0, G^λ(t)} at an optimum (the objective is linear in H), so
  one boolean n_{λ,t} <= g_{λ,t} per step where asking is cheaper than the conflict
  (scaled k4 G < scaled k2 G); the conflict term becomes k2 G (g - n), the deviation
  k4 G n. n_{λ,0} is omitted: the conflict sum starts at t = 1, so asking at t = 0
  never pays. (5a): y_{f,T} >= h_{f,t-1} for every demand.
* Zero-conflict sources (section 2.3): g_{λ,t} = 0 at their forbidden steps.

Tightenings (valid for every plan, so they change no optimum, only the LP relaxation):
(4) is aggregated per fluent and step, Σ_{a: f ∈ P_a} x_{a,t} <= y_{f,t-1} (valid by (8));
for the facts of an exactly-one group (the robot's location: every adder requires and
deletes another member) (6), (7) and the frame axiom become the state-change equation
y_{f,t} = y_{f,t-1} + Σ_{add(f)} x - Σ_{del(f)} x and Σ_{f ∈ group} y_{f,t} = 1 is added.
Dominance (exact for the lexicographic optimum): a NOOP at t is never followed at t + 1
by a *neutral* action (no demand, not in Ω^±): swapping the two keeps every state from
t + 1 on, every term of the objective, and lowers the tie-break by one.

Objective (integer): every real coefficient c becomes round(scale · c) *per term*; the
tie-break "prefer acting early" is a lexicographic second objective folded in as
M · primary + Σ_t t · (1 - x_{NOOP,t}) with M = T (T + 1) / 2 + 1. Exactness: primary
values are integers, so two plans whose primaries differ differ by >= M in the folded
objective, while their tie-break values differ by at most Σ_t t = T (T + 1) / 2 < M.

Scaling bound: a plan's scaled primary differs from scale · (its real objective) by at
most N / 2, N = the number of non-zero terms in the plan (<= T (1 + |demands| + 2 |Λ|)).
Hence the scaled optimum is a real optimum whenever the real gap between the best and
second-best plan exceeds N / scale. On the paper's examples (0/1 profiles, k's multiples
of 0.1) every coefficient is exact at ``SCALE`` and distinct objective values differ by
>= 0.1, while even off-grid profiles give N / SCALE <= 20 (1 + 1 + 4) / 10^4 = 0.012 at
T = 20 (``test_scaling`` compares against scale x 100).

Model reduction (:func:`reduce`), exact for the lexicographic optimum:

* forward: R_t, the facts a relaxed (delete-free) planning graph reaches by step t, with
  step 1 exact from I_R; an operator is kept at t only if its non-ξ preconditions are in
  R_{t-1} and (11) allows it. y_{f,t} = 0 for f ∉ R_t.
* backward relevance: Need_T = positive goal facts (plus every demanded ξ fluent when
  negotiating, for (5a)); an operator is kept at t if it adds a fact of Need_t, deletes a
  fact some negative precondition or negative goal mentions, frees a resource (Ω^-), or
  its scaled demand reward exceeds its scaled cost; Need_{t-1} = Need_t ∪ the non-ξ
  preconditions of the operators kept at t. Replacing every dropped action of an
  optimal plan by NOOP keeps it valid (the last adder of each needed fact is kept, no
  dropped action deletes a fact needed false), never raises g, cost or conflict, loses
  no demand reward worth its cost and strictly lowers the tie-break, so no
  lexicographically optimal plan contains a dropped action. y_{f,t} is dropped for
  t > max{t : f ∈ Need_t} (nothing reads it).

The solve's :class:`~cohab_planner.deadline.Deadline` is checked at every step of every
constraint group (and of the reduction); once it has passed the solve is UNKNOWN and CP-SAT
is not started. CP-SAT gets the time that is left.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field

from cohab_core.errors import OutOfTimeError, PlanningError
from cohab_core.plan import PlanResult
from cohab_core.task import indices
from ortools.sat.python import cp_model

from .cpsat import new_solver
from .deadline import Deadline, stopping_at
from .negotiation import requests
from .problem import SCALE, PlanningProblem, tiebreak_weight

Var = cp_model.IntVar
LinearExpr = cp_model.LinearExpr


@dataclass(frozen=True)
class Coefficients:
    """The integer objective coefficients round(scale · real coefficient)."""

    scale: int
    cost: tuple[int, ...]
    """Operator k -> k1 C_a."""
    placed: tuple[float, ...]
    """Operator k -> scale c_y x its ξ add effects (x (T - t + 1) at step t)."""
    conflict: dict[str, tuple[int, ...]]
    """λ -> k2 G^λ(t), t = 0..T."""
    demand: dict[int, tuple[int, ...]]
    """ξ fact -> k3 G^f(t) - c_h, t = 0..T (rewards h_{f,t}; ``Weights.demand_reward``)."""
    deviation: dict[str, tuple[int, ...]]
    """λ -> k4 G^λ(t), t = 0..T."""


def coefficients(problem: PlanningProblem, scale: int = SCALE) -> Coefficients:
    """Round every objective coefficient of the problem at ``scale``."""
    if not isinstance(scale, int) or scale < 1:
        raise PlanningError(f'scale {scale!r} must be an integer >= 1')
    w = problem.weights

    def row(k: float, values: Sequence[float]) -> tuple[int, ...]:
        return tuple(round(scale * k * v) for v in values)

    return Coefficients(
        scale,
        tuple(round(scale * w.k1 * op.cost) for op in problem.operators),
        tuple(scale * w.placed_cost * problem.placed_steps(k, problem.horizon)
              for k in range(len(problem.operators))),
        {lam: row(w.k2, g) for lam, g in problem.usage.items()},
        {f: tuple(round(scale * w.demand_reward(v)) for v in g)
         for f, g in problem.fluent.items()},
        {lam: row(w.k4, g) for lam, g in problem.usage.items()})


@dataclass(frozen=True)
class Reduction:
    """Which x_{a,t} and y_{f,t} the model creates."""

    actions: tuple[frozenset[int], ...]
    """Index t-1: operators kept at step t."""
    reachable: tuple[int, ...]
    """Index t: bit set R_t of facts that may hold at step t."""
    last_needed: tuple[int, ...]
    """Fact -> last step t at which y_{f,t} is read (-1: never after step 0)."""
    reduced: bool = True


def full(problem: PlanningProblem) -> Reduction:
    """No reduction: every operator at every step, every y_{f,t} (the paper's model)."""
    horizon, n = problem.horizon, len(problem.task.facts)
    everything = frozenset(range(len(problem.operators)))
    return Reduction((everything,) * horizon, ((1 << n) - 1,) * (horizon + 1), (horizon,) * n,
                     reduced=False)


def reduce(problem: PlanningProblem, coef: Coefficients | None = None,
           deadline: Deadline | None = None) -> Reduction:
    """Forward reachability and backward relevance per step (see the module docstring)."""
    coef = coef or coefficients(problem)
    deadline = deadline or Deadline()
    xi_mask = problem.xi_mask
    pres = [op.pre_mask & ~xi_mask for op in problem.operators]  # non-ξ preconditions
    actions, reachable = _forward(problem, pres, deadline)
    actions, last = _backward(problem, actions, coef, pres, deadline)
    return Reduction(actions, reachable, last)


def _forward(problem: PlanningProblem, pres: list[int],
             deadline: Deadline) -> tuple[tuple[frozenset[int], ...], tuple[int, ...]]:
    """A_t and R_t of the relaxed planning graph; step 1 is exact from I_R."""
    state0 = problem.task.init & ~problem.xi_mask  # (2): y_{f,0} = 0 for f ∈ ξ
    reached, reach, acts = state0, [state0], []
    for t in range(1, problem.horizon + 1):
        deadline.check('reduction')
        kept = []
        for k, op in enumerate(problem.operators):
            if reached & pres[k] != pres[k] or not problem.allowed(k, t):
                continue
            if t == 1 and state0 & op.neg_mask:
                continue
            kept.append(k)
        for k in kept:
            reached |= problem.operators[k].add_mask
        acts.append(frozenset(kept))
        reach.append(reached)
    return tuple(acts), tuple(reach)


def _backward(problem: PlanningProblem, actions: tuple[frozenset[int], ...],
              coef: Coefficients, pres: list[int],
              deadline: Deadline) -> tuple[tuple[frozenset[int], ...], tuple[int, ...]]:
    """Drop operators irrelevant at their step; return kept sets and last-read steps."""
    ops, horizon = problem.operators, problem.horizon
    pos_goal, neg_goal = _goal_masks(problem)
    need = pos_goal
    if problem.weights.negotiate:  # (5a) reads y_{f,T} of every demanded ξ fluent
        for k in range(len(ops)):
            for i in problem.demands(k):
                need |= 1 << i
    neg_rel = neg_goal
    for op in ops:
        neg_rel |= op.neg_mask
    frees = frozenset().union(*problem.free.values()) if problem.free else frozenset()
    n = len(problem.task.facts)
    last = [-1] * n
    for i in range(n):
        if need >> i & 1 or neg_rel >> i & 1:
            last[i] = horizon
    kept_by_step: list[frozenset[int]] = [frozenset()] * horizon
    for t in range(horizon, 0, -1):
        deadline.check('reduction')
        kept = []
        for k in actions[t - 1]:
            op = ops[k]
            reward = sum(coef.demand[i][t - 1] for i in problem.demands(k))
            if (op.add_mask & need or op.del_mask & neg_rel or k in frees
                    or reward > coef.cost[k]):
                kept.append(k)
        kept_by_step[t - 1] = frozenset(kept)
        for k in kept:
            for i in indices(pres[k] & ~need):
                last[i] = max(last[i], t - 1)
            need |= pres[k]
    return tuple(kept_by_step), tuple(last)


def _goal_masks(problem: PlanningProblem) -> tuple[int, int]:
    masks = problem.task.goal_masks()
    if masks is None:
        return 0, 0  # statics make the goal impossible: reported by build()
    return masks


@dataclass
class FactoredModel:
    """A built CP-SAT model with its variable tables."""

    problem: PlanningProblem
    model: cp_model.CpModel
    coef: Coefficients
    reduction: Reduction
    deadline: Deadline = field(default_factory=Deadline)
    """Checked at every step of every constraint group."""
    x: dict[tuple[int, int], Var] = field(default_factory=dict)
    """(operator, t) -> x_{a,t}."""
    noop: dict[int, Var] = field(default_factory=dict)
    y: dict[tuple[int, int], Var] = field(default_factory=dict)
    g: dict[tuple[str, int], Var] = field(default_factory=dict)
    h: dict[tuple[int, int], Var] = field(default_factory=dict)
    """(ξ fact, t) -> h_{f,t}, t = 0..T-1."""
    n: dict[tuple[str, int], Var] = field(default_factory=dict)
    primary: list[tuple[Var, int]] = field(default_factory=list)
    infeasible: str = ''
    """Set when the model is infeasible by construction (the reason)."""

    def size(self) -> dict[str, int]:
        """Variable and constraint counts."""
        proto = self.model.proto
        return {'x': len(self.x) + len(self.noop), 'y': len(self.y), 'g': len(self.g),
                'h': len(self.h), 'n': len(self.n), 'variables': len(proto.variables),
                'constraints': len(proto.constraints)}

    def y_value(self, f: int, t: int) -> Var | int:
        """y_{f,t}: a variable, or the constant it is known to be."""
        if t == 0:
            return 0 if f in self.problem.xi else self.problem.task.init >> f & 1  # (1), (2)
        if not self.reduction.reachable[t] >> f & 1:
            return 0
        var = self.y.get((f, t))
        if var is None:
            raise PlanningError(f'internal: y_{f},{t} read but not created')
        return var

    def g_value(self, lam: str, t: int) -> Var | int:
        """g_{λ,t}: a variable or a constant."""
        if t == 0:
            atom = self.problem.usage_atom.get(lam)
            return 0 if atom is None else self.problem.task.init >> atom & 1
        return self.g.get((lam, t), 0)


def build(problem: PlanningProblem, *, reduce_model: bool = True, scale: int = SCALE,
          deadline: Deadline | None = None) -> FactoredModel:
    """Build the CP-SAT model of (1)-(17) for ``problem``, one constraint group at a time.

    Raises OutOfTimeError when ``deadline`` passes during the build.
    """
    deadline = deadline or Deadline()
    coef = coefficients(problem, scale)
    red = reduce(problem, coef, deadline) if reduce_model else full(problem)
    fm = FactoredModel(problem, cp_model.CpModel(), coef, red, deadline)
    masks = problem.task.goal_masks()
    if masks is None:
        fm.infeasible = 'the goal contradicts the static facts'
        return fm
    groups = exactly_one_groups(problem, deadline)
    _add_actions(fm)
    _add_states(fm, groups)
    _add_preconditions(fm)
    fm.infeasible = _add_goal(fm, *masks)
    if not fm.infeasible:
        _add_demands(fm)
        fm.infeasible = _add_usage(fm)
    if fm.infeasible:
        return fm
    _add_invariants(fm, groups)
    _add_dominance(fm)
    if problem.weights.negotiate:
        _add_negotiation(fm)
    _add_objective(fm)
    return fm


def _add_actions(fm: FactoredModel) -> None:
    """(13) x_{a,t} for the kept operators and x_{NOOP,t}; (8) exactly one action per step."""
    m = fm.model
    for t in range(1, fm.problem.horizon + 1):
        fm.deadline.check('factored steps', t - 1)
        fm.noop[t] = m.new_bool_var(f'noop_{t}')
        for k in sorted(fm.reduction.actions[t - 1]):
            fm.x[k, t] = m.new_bool_var(f'x_{k}_{t}')
        m.add_exactly_one([fm.noop[t], *(fm.x[k, t] for k in sorted(fm.reduction.actions[t - 1]))])


def _add_states(fm: FactoredModel, groups: list[tuple[int, ...]]) -> None:
    """(12) y_{f,t} with (6), (7), the frame axiom and the add effect; (1), (2) fix y_{f,0}.

    The facts of an exactly-one group get the state-change equation instead.
    """
    problem, red, m = fm.problem, fm.reduction, fm.model
    n_facts = len(problem.task.facts)
    adders: list[list[int]] = [[] for _ in range(n_facts)]
    deleters: list[list[int]] = [[] for _ in range(n_facts)]
    for k, op in enumerate(problem.operators):
        for i in op.add:
            adders[i].append(k)
        for i in op.delete:
            deleters[i].append(k)
    for t in range(1, problem.horizon + 1):
        fm.deadline.check('states')
        for f in range(n_facts):
            if red.reachable[t] >> f & 1 and t <= red.last_needed[f]:
                fm.y[f, t] = m.new_bool_var(f'y_{f}_{t}')
    flow = {f for group in groups for f in group}
    for n, ((f, t), y) in enumerate(fm.y.items()):
        if n % 1024 == 0:
            fm.deadline.check('states')
        prev = fm.y_value(f, t - 1)
        adds = [fm.x[k, t] for k in adders[f] if (k, t) in fm.x]
        dels = [fm.x[k, t] for k in deleters[f] if (k, t) in fm.x]
        if f in flow:
            # (6), (7) and the frame axiom as one state-change equation: in an
            # exactly-one group every deleter requires f and every adder another member.
            m.add(y == prev + sum(adds) - sum(dels))
            continue
        m.add(y <= prev + sum(adds))           # (6)
        m.add(y + sum(dels) <= 1)              # (7)
        m.add(y >= prev - sum(dels))           # frame axiom (fix)
        for x in adds:
            m.add(y >= x)                      # add effect (fix)


def _add_preconditions(fm: FactoredModel) -> None:
    """(4) preconditions on non-ξ fluents, and negative preconditions (fix).

    Aggregated over the step's actions: Σ_{a: f ∈ P_a} x_{a,t} <= y_{f,t-1} is valid by (8)
    and tighter in the LP.
    """
    problem, m, ops = fm.problem, fm.model, fm.problem.operators
    for t in range(1, problem.horizon + 1):
        fm.deadline.check('preconditions')
        needs: dict[int, list[Var]] = {}
        bans: dict[int, list[Var]] = {}
        for k in sorted(fm.reduction.actions[t - 1]):
            for f in ops[k].pre:
                if f not in problem.xi:
                    needs.setdefault(f, []).append(fm.x[k, t])
            for f in ops[k].pre_neg:
                bans.setdefault(f, []).append(fm.x[k, t])
        for f, xs in sorted(needs.items()):
            _at_most(m, sum(xs), fm.y_value(f, t - 1))
        for f, xs in sorted(bans.items()):
            _at_most(m, sum(xs), 1 - fm.y_value(f, t - 1))


def _add_goal(fm: FactoredModel, pos_goal: int, neg_goal: int) -> str:
    """(3) y_{f,T} = 1, negative goal literals y_{f,T} = 0; why it is infeasible, or ''."""
    problem, m, horizon = fm.problem, fm.model, fm.problem.horizon
    for f in range(len(problem.task.facts)):
        if pos_goal >> f & 1:
            y = fm.y_value(f, horizon)
            if isinstance(y, int):
                if y == 0:
                    return (f'goal unreachable within T = {horizon}: '
                            f'{problem.task.facts[f]} cannot hold at step {horizon}')
            else:
                m.add(y == 1)
        if neg_goal >> f & 1:
            y = fm.y_value(f, horizon)
            if not isinstance(y, int):
                m.add(y == 0)
    return ''


def _add_demands(fm: FactoredModel) -> None:
    """(15) demands h_{f,t-1} with (5), (11) and, when negotiating, (5a).

    (5) h_{f,t-1} = Σ_{a: f ∈ P_a} x_{a,t}; (11) h = 1 ⇒ G^f(t-1) >= ε; (5a) h_{f,t-1} <= y_{f,T}.
    """
    problem, m, horizon = fm.problem, fm.model, fm.problem.horizon
    eps = problem.weights.epsilon
    for t in range(1, horizon + 1):
        fm.deadline.check('demands')
        demanders: dict[int, list[Var]] = {}
        for k in sorted(fm.reduction.actions[t - 1]):
            for f in problem.demands(k):
                demanders.setdefault(f, []).append(fm.x[k, t])
        for f, xs in sorted(demanders.items()):
            h = fm.h[f, t - 1] = m.new_bool_var(f'h_{f}_{t - 1}')
            m.add(h == sum(xs))                                     # (5)
            if problem.fluent[f][t - 1] < eps:
                m.add(h == 0)                                       # (11)
            if problem.weights.negotiate:
                _at_most(m, h, fm.y_value(f, horizon))              # (5a)


def _add_usage(fm: FactoredModel) -> str:
    """(14) usage g_{λ,t} by (10), (9) and the zero-conflict steps; why infeasible, or ''.

    (10) exactly, as four inequalities; (9) each λ locked at most once; g_{λ,t} = 0 at a
    step a zero-conflict source uses λ.
    """
    problem, m = fm.problem, fm.model
    for lam in problem.resources.objects:
        if lam not in problem.usage_atom:
            continue
        fm.deadline.check('usage')
        if 0 in problem.forbidden[lam] and fm.g_value(lam, 0):
            return f'the robot holds {lam} at step 0, which a zero-conflict profile forbids'
        locks_all = []
        for t in range(1, problem.horizon + 1):
            locks = [fm.x[k, t] for k in sorted(problem.lock[lam]) if (k, t) in fm.x]
            frees = [fm.x[k, t] for k in sorted(problem.free[lam]) if (k, t) in fm.x]
            locks_all += locks
            prev = fm.g_value(lam, t - 1)
            if isinstance(prev, int) and not prev and not locks:
                continue  # g_{λ,t} = 0: the robot cannot hold λ yet
            g = fm.g[lam, t] = m.new_bool_var(f'g_{lam}_{t}')
            for x in locks:
                m.add(g >= x)                                       # (10) lock
            for x in frees:
                m.add(g + x <= 1)                                   # (10) free
            m.add(g >= prev - sum(locks) - sum(frees))              # (10) persist
            m.add(g <= prev + sum(locks))                           # (10) no lock
            if t in problem.forbidden[lam]:
                m.add(g == 0)                                       # zero conflict
        if len(locks_all) > 1:
            m.add(sum(locks_all) <= 1)                              # (9)
    return ''


def _add_invariants(fm: FactoredModel, groups: list[tuple[int, ...]]) -> None:
    """Redundant Σ_{f ∈ group} y_{f,t} = 1 for the exactly-one groups, kept by (6), (7).

    Valid for every plan (e.g. the robot is in one location); it tightens the LP.
    """
    for group in groups:
        fm.deadline.check('invariants')
        for t in range(1, fm.problem.horizon + 1):
            ys = [fm.y_value(f, t) for f in group
                  if (f, t) in fm.y or not fm.reduction.reachable[t] >> f & 1]
            if len(ys) == len(group):
                fm.model.add(sum(ys) == 1)


def _add_dominance(fm: FactoredModel) -> None:
    """Dominance: a NOOP at t excludes a neutral action at t + 1 (see the module docstring).

    Neutral: no demand (5) and not in Ω^± of (10); waiting before one is never
    lexicographically optimal.
    """
    problem, red = fm.problem, fm.reduction
    neutral = {k for k in range(len(problem.operators)) if _neutral(problem, k)}
    for t in range(1, problem.horizon):
        fm.deadline.check('dominance')
        moves = [fm.x[k, t + 1] for k in sorted(red.actions[t]) if k in neutral]
        if moves:
            fm.model.add_at_most_one([fm.noop[t], *moves])


def _add_negotiation(fm: FactoredModel) -> None:
    """(16), (17): H^λ(t) = G^λ(t) (1 - n_{λ,t}) with n <= g, only where asking is cheaper."""
    coef = fm.coef
    fm.deadline.check('negotiation')
    for (lam, t), g in fm.g.items():
        if coef.deviation[lam][t] < coef.conflict[lam][t]:
            nv = fm.n[lam, t] = fm.model.new_bool_var(f'n_{lam}_{t}')
            fm.model.add(nv <= g)


def _add_objective(fm: FactoredModel) -> None:
    """k1 cost + k2 conflict - k3 demand + k4 deviation (scaled), then the tie-break."""
    coef, terms = fm.coef, fm.primary
    fm.deadline.check('objective')
    horizon = fm.problem.horizon
    for (k, t), x in fm.x.items():
        terms.append((x, coef.cost[k] + round(coef.placed[k] * (horizon - t + 1))))
    for (lam, t), g in fm.g.items():
        terms.append((g, coef.conflict[lam][t]))
    for (lam, t), nv in fm.n.items():
        terms.append((nv, coef.deviation[lam][t] - coef.conflict[lam][t]))
    for (f, t), h in fm.h.items():
        terms.append((h, -coef.demand[f][t]))
    terms[:] = [(v, c) for v, c in terms if c]
    big = tiebreak_weight(horizon)
    early = [(1 - fm.noop[t]) * t for t in range(1, horizon + 1)]
    fm.model.minimize(sum(c * big * v for v, c in terms) + sum(early))


def _neutral(problem: PlanningProblem, k: int) -> bool:
    """No demand (5) and neither locks nor frees a resource: its timing is free."""
    return not problem.demands(k) and not any(
        k in problem.lock[lam] or k in problem.free[lam] for lam in problem.lock)


def exactly_one_groups(problem: PlanningProblem,
                       deadline: Deadline | None = None) -> list[tuple[int, ...]]:
    """Fact groups of which exactly one holds in every reachable state.

    Candidates are the facts of one predicate that agree on all arguments but one (as in
    Fast Downward's invariant synthesis); a candidate is kept when exactly one of its
    facts is in y_0 (ξ fluents excluded) and every operator that deletes or adds one of
    them deletes exactly one it requires and adds exactly one.
    """
    facts = problem.task.facts
    candidates: dict[tuple, list[int]] = {}
    for i, f in enumerate(facts):
        if i in problem.xi:
            continue
        for pos in range(len(f.args)):
            key = (f.predicate, pos, f.args[:pos] + f.args[pos + 1:])
            candidates.setdefault(key, []).append(i)
    init = problem.task.init
    deadline = deadline or Deadline()
    groups = []
    for members in candidates.values():
        deadline.check('invariants')
        if len(members) < 2:
            continue
        mask = sum(1 << i for i in members)
        if bin(init & mask).count('1') != 1:
            continue
        ok = True
        for op in problem.operators:
            added, deleted = op.add_mask & mask, op.del_mask & mask
            if not added and not deleted:
                continue
            if (bin(added).count('1') != 1 or bin(deleted).count('1') != 1
                    or not deleted & op.pre_mask):
                ok = False
                break
        if ok:
            groups.append(tuple(members))
    return groups


def _at_most(m: cp_model.CpModel, x: Var | LinearExpr, bound: Var | LinearExpr | int) -> None:
    """Post x <= bound; skip a constant bound >= 1 and fix x to 0 under a bound of 0."""
    if isinstance(bound, int):
        if bound <= 0:
            m.add(x == 0)
        return
    m.add(x <= bound)


def solve_factored(problem: PlanningProblem, *, time_limit: float = 10.0, workers: int = 2,
                   hint: Sequence[int | None] | None = None, reduce_model: bool = True,
                   scale: int = SCALE, deadline: Deadline | None = None) -> PlanResult:
    """Build and solve the factored model; status, plan and real-valued terms.

    ``hint`` is a plan (operator indices, None = NOOP) aligned with this problem's steps;
    ``deadline`` (default: ``time_limit`` from now) bounds building and search.
    """
    deadline = deadline or Deadline.after(time_limit)
    start = deadline.start
    common = {'horizon': problem.horizon, 'behaviour': problem.behaviour,
              'encoding': 'factored'}
    try:
        fm = build(problem, reduce_model=reduce_model, scale=scale, deadline=deadline)
        if not fm.infeasible and hint is not None:
            _add_hint(fm, hint)
        deadline.check('factored model')
    except OutOfTimeError as stop:
        return PlanResult('UNKNOWN', seconds=deadline.elapsed(),
                          reason=f'time limit reached while building the model ({stop.stage}) '
                                 f'after {deadline.elapsed():.3g} s', **common)
    time_limit = deadline.at - start
    if fm.infeasible:
        return PlanResult('INFEASIBLE', seconds=time.perf_counter() - start,
                          reason=fm.infeasible, **common)
    solver = new_solver()
    solver.parameters.max_time_in_seconds = deadline.search_limit()
    solver.parameters.num_workers = int(workers)
    # Probing in presolve costs more than it saves on these models (measured: T = 20
    # proves in ~0.3 s instead of ~1 s).
    solver.parameters.cp_model_probing_level = 0
    with stopping_at(deadline, solver):
        status = solver.status_name(solver.solve(fm.model))
    seconds = time.perf_counter() - start
    if status not in ('OPTIMAL', 'FEASIBLE'):
        reason = {'INFEASIBLE': _infeasible_reason(problem),
                  'UNKNOWN': f'no plan found within the time limit of {time_limit:.3g} s',
                  'MODEL_INVALID': fm.model.validate()}.get(status, status)
        return PlanResult(status, seconds=seconds, reason=reason, **common)
    plan = decode(fm, solver)
    terms = problem.objective(plan)
    asked: dict[str, list[int]] = {}
    for (lam, t), nv in sorted(fm.n.items()):
        if solver.value(nv):
            asked.setdefault(lam, []).append(t)
    return PlanResult(status, tuple(None if k is None else problem.operators[k] for k in plan),
                      terms['objective'], terms, seconds, requests=requests(problem, asked),
                      **common)


def decode(fm: FactoredModel, solver: cp_model.CpSolver) -> list[int | None]:
    """Read the plan (operator index per step, None = NOOP) off a solution."""
    plan: list[int | None] = [None] * fm.problem.horizon
    for (k, t), x in fm.x.items():
        if solver.value(x):
            plan[t - 1] = k
    return plan


def _add_hint(fm: FactoredModel, hint: Sequence[int | None]) -> None:
    """AddHint on x and NOOP for the hinted steps (unknown or pruned actions are skipped)."""
    for t in range(1, fm.problem.horizon + 1):
        k = hint[t - 1] if t - 1 < len(hint) else None
        if k is not None and (k, t) not in fm.x:
            return  # the hint leaves the reduced model here: hint only the prefix
        fm.model.add_hint(fm.noop[t], k is None)
        for kk in sorted(fm.reduction.actions[t - 1]):
            fm.model.add_hint(fm.x[kk, t], kk == k)


def _infeasible_reason(problem: PlanningProblem) -> str:
    """Why a T-step plan does not exist, in words."""
    parts = []
    if any(problem.forbidden[lam] for lam in problem.forbidden):
        parts.append('zero-conflict profiles')
    if problem.weights.negotiate:
        parts.append('restoring every demanded fluent by T (5a)')
    parts.append('the availability of the resources (11)')
    return (f'goal unreachable within T = {problem.horizon} steps under '
            + ', '.join(parts))
