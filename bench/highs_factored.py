"""The paper's factored integer program (section 2.4, 3.3) as a MIP for HiGHS.

Variables x_{a,t} (13, NOOP included), y_{f,t} (12), g_{λ,t} (14); h_{f,t} (15) is
substituted by (5) (h_{f,t-1} = x_{a,t} for the actions demanding f). Constraints (1)-(4),
(6)-(9), (10) as four linear inequalities (exact with (8)), (11) as fixing x to 0, plus the
fixes of ``problem.py``: frame axiom, negative preconditions and goals, zero-conflict steps;
negotiation adds H^λ(t) ∈ [0, G^λ(t)] (16, 17), the product g H as w >= H - G (1 - g),
and (5a). The objective is the real-valued one of ``PlanningProblem.objective`` (no
scaling, no tie-break), as in the authors' Gurobi model; no model reduction.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import highspy
import numpy as np
from cohab_planner.problem import PlanningProblem

INF = highspy.kHighsInf


@dataclass(frozen=True)
class HighsResult:
    """Status, real objective, plan and timings of one HiGHS solve."""

    status: str
    objective: float
    plan: tuple[int | None, ...]
    seconds: float
    columns: int
    rows: int


class _Builder:
    def __init__(self) -> None:
        self.cost: list[float] = []
        self.lower: list[float] = []
        self.upper: list[float] = []
        self.integer: list[bool] = []
        self.rows_lo: list[float] = []
        self.rows_hi: list[float] = []
        self.starts: list[int] = [0]
        self.index: list[int] = []
        self.value: list[float] = []
        self.offset = 0.0

    def var(self, lo: float = 0.0, hi: float = 1.0, cost: float = 0.0,
            integer: bool = True) -> int:
        self.cost.append(cost)
        self.lower.append(lo)
        self.upper.append(hi)
        self.integer.append(integer)
        return len(self.cost) - 1

    def row(self, terms: list[tuple[int, float]], lo: float, hi: float) -> None:
        if not terms:
            return
        for j, v in terms:
            self.index.append(j)
            self.value.append(v)
        self.starts.append(len(self.index))
        self.rows_lo.append(lo)
        self.rows_hi.append(hi)


def solve_highs(problem: PlanningProblem, time_limit: float = 60.0) -> HighsResult:
    """Build the factored MIP of ``problem`` and solve it with HiGHS to proven optimality."""
    t0 = time.perf_counter()
    task, w, n_steps = problem.task, problem.weights, problem.horizon
    ops = task.operators
    n_ops, n_facts = len(ops), len(task.facts)
    xi = problem.xi
    masks = task.goal_masks()
    if masks is None:
        return HighsResult('INFEASIBLE', float('nan'), (), time.perf_counter() - t0, 0, 0)
    goal_pos, goal_neg = masks
    m = _Builder()
    # x_{a,t} with cost k1 C_a - k3 Σ_f G^f(t-1); (11) as an upper bound of 0.
    x = {}
    for t in range(1, n_steps + 1):
        for k, op in enumerate(ops):
            demanded = problem.demands(k)
            cost = w.k1 * op.cost - w.k3 * sum(problem.fluent[i][t - 1] for i in demanded)
            x[k, t] = m.var(hi=1.0 if problem.allowed(k, t) else 0.0, cost=cost)
        x[None, t] = m.var()
    # y_{f,t}: (1), (2) at t = 0, (3) at T.
    y = {}
    for t in range(n_steps + 1):
        for f in range(n_facts):
            lo = hi = None
            if t == 0:
                lo = hi = float(bool(task.init >> f & 1) and f not in xi)
            elif t == n_steps and goal_pos >> f & 1:
                lo, hi = 1.0, 1.0
            elif t == n_steps and goal_neg >> f & 1:
                lo, hi = 0.0, 0.0
            y[f, t] = m.var(0.0 if lo is None else lo, 1.0 if hi is None else hi)
    adders = {f: [k for k, op in enumerate(ops) if f in op.add] for f in range(n_facts)}
    deleters = {f: [k for k, op in enumerate(ops) if f in op.delete] for f in range(n_facts)}
    for t in range(1, n_steps + 1):
        m.row([(x[k, t], 1.0) for k in range(n_ops)] + [(x[None, t], 1.0)], 1.0, 1.0)  # (8)
        for k, op in enumerate(ops):
            for f in op.pre:
                if f not in xi:
                    m.row([(x[k, t], 1.0), (y[f, t - 1], -1.0)], -INF, 0.0)  # (4)
            for f in op.pre_neg:
                m.row([(x[k, t], 1.0), (y[f, t - 1], 1.0)], -INF, 1.0)
        for f in range(n_facts):
            add = [(x[k, t], 1.0) for k in adders[f]]
            dele = [(x[k, t], 1.0) for k in deleters[f]]
            m.row([(y[f, t], 1.0), (y[f, t - 1], -1.0)] + [(j, -v) for j, v in add],
                  -INF, 0.0)  # (6)
            m.row([(y[f, t], 1.0)] + dele, -INF, 1.0)  # (7)
            m.row([(y[f, t], 1.0), (y[f, t - 1], -1.0)] + dele, 0.0, INF)  # frame axiom
            m.row([(y[f, t], 1.0)] + [(j, -v) for j, v in add], 0.0, INF)  # add effect
    # g_{λ,t} (10), (9), zero conflict; negotiation's H and w.
    for lam in sorted(problem.usage_atom):
        g0 = float(task.init >> problem.usage_atom[lam] & 1)
        if g0 and 0 in problem.forbidden[lam]:
            return HighsResult('INFEASIBLE', float('nan'), (), time.perf_counter() - t0, 0, 0)
        prev = m.var(g0, g0)
        m.row([(x[k, t], 1.0) for t in range(1, n_steps + 1) for k in problem.lock[lam]],
              -INF, 1.0)  # (9)
        for t in range(1, n_steps + 1):
            g_t = problem.usage[lam][t]
            hi = 0.0 if t in problem.forbidden[lam] else 1.0
            if w.negotiate:
                g = m.var(0.0, hi)
                h_t = m.var(0.0, g_t, cost=-w.k4, integer=False)  # (16), (17)
                prod = m.var(0.0, INF, cost=w.k2, integer=False)  # w = g H
                m.row([(prod, 1.0), (h_t, -1.0), (g, -g_t)], -g_t, INF)
                m.offset += w.k4 * g_t
            else:
                g = m.var(0.0, hi, cost=w.k2 * g_t)
            lock = [(x[k, t], 1.0) for k in problem.lock[lam]]
            free = [(x[k, t], 1.0) for k in problem.free[lam]]
            m.row([(g, 1.0)] + [(j, -1.0) for j, _ in lock], 0.0, INF)
            m.row([(g, 1.0)] + free, -INF, 1.0)
            m.row([(g, 1.0), (prev, -1.0)] + free, 0.0, INF)
            m.row([(g, 1.0), (prev, -1.0)] + [(j, -1.0) for j, _ in lock], -INF, 0.0)
            prev = g
    if w.negotiate:  # (5a)
        for t in range(1, n_steps + 1):
            for k in range(n_ops):
                for f in problem.demands(k):
                    m.row([(y[f, n_steps], 1.0), (x[k, t], -1.0)], 0.0, INF)
    lp = highspy.HighsLp()
    lp.num_col_ = len(m.cost)
    lp.num_row_ = len(m.rows_lo)
    lp.col_cost_ = np.array(m.cost)
    lp.col_lower_ = np.array(m.lower)
    lp.col_upper_ = np.array(m.upper)
    lp.row_lower_ = np.array(m.rows_lo)
    lp.row_upper_ = np.array(m.rows_hi)
    lp.offset_ = m.offset
    lp.a_matrix_.format_ = highspy.MatrixFormat.kRowwise
    lp.a_matrix_.start_ = np.array(m.starts, dtype=np.int32)
    lp.a_matrix_.index_ = np.array(m.index, dtype=np.int32)
    lp.a_matrix_.value_ = np.array(m.value)
    lp.integrality_ = [highspy.HighsVarType.kInteger if i else highspy.HighsVarType.kContinuous
                       for i in m.integer]
    h = highspy.Highs()
    h.setOptionValue('output_flag', False)
    h.setOptionValue('time_limit', float(time_limit))
    h.setOptionValue('mip_rel_gap', 0.0)
    h.setOptionValue('mip_abs_gap', 1e-7)
    h.passModel(lp)
    h.run()
    status = h.modelStatusToString(h.getModelStatus())
    seconds = time.perf_counter() - t0
    if status != 'Optimal':
        return HighsResult(status.upper(), float('nan'), (), seconds, lp.num_col_, lp.num_row_)
    values = h.getSolution().col_value
    plan = tuple(next((k for k in range(n_ops) if values[x[k, t]] > 0.5), None)
                 for t in range(1, n_steps + 1))
    return HighsResult('OPTIMAL', h.getInfo().objective_function_value, plan, seconds,
                       lp.num_col_, lp.num_row_)
