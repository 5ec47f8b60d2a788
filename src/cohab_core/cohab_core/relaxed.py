"""The delete relaxation: fact costs through the relaxed planning graph (sections 2.2.1, 2.2.2).

One Dijkstra-style propagation serves h_max, h_add and the graph's levels: the facts of the
state cost 0, an operator fires once all its preconditions are reached and costs its own
cost plus the *combination* of their costs, and a fact costs its cheapest achiever. h_max
combines with ``max`` (admissible and consistent: the A* of cohab_core.search),
h_add with the sum (the estimates of cohab_recognition.fast); ``max`` with unit costs gives
each fact's first level in the relaxed planning graph (Blum & Furst [2]), from which goal
extension builds Ψ. Deletes and negative preconditions are ignored, so a table depends only
on which precondition facts hold: tables are cached by ``state & pre_mask``.
"""

from __future__ import annotations

import heapq
import math
from typing import Literal

from .task import GroundTask, State, indices

INF = math.inf

Combination = Literal['max', 'sum']


class RelaxedCosts:
    """Relaxed fact-cost tables of one task under ``combination``, cached by state."""

    def __init__(self, task: GroundTask, combination: Combination, max_entries: int, *,
                 unit_costs: bool = False) -> None:
        if combination not in ('max', 'sum'):
            raise ValueError(f"combination {combination!r} is neither 'max' nor 'sum'")
        self.task = task
        self.combination = combination
        self.max_entries = max_entries
        ops = task.operators
        nf = len(task.facts)
        self.pre_mask = 0
        for op in ops:
            self.pre_mask |= op.pre_mask
        self._pre = [tuple(op.pre) for op in ops]
        self._add = [tuple(op.add) for op in ops]
        self._cost = [1 if unit_costs else op.cost for op in ops]
        self._n_pre = [len(p) for p in self._pre]
        self._pre_of: list[list[int]] = [[] for _ in range(nf)]
        self._deleters: list[list[int]] = [[] for _ in range(nf)]
        for j, op in enumerate(ops):
            for i in op.pre:
                self._pre_of[i].append(j)
            for i in op.delete:
                self._deleters[i].append(j)
        self._free = [j for j, op in enumerate(ops) if not op.pre]
        self._tables: dict[State, list[float]] = {}

    def table(self, state: State) -> list[float]:
        """Cost of every fact from ``state``; read it only for facts ``state`` lacks.

        Precondition facts of the state cost 0; other facts of the state may not, as the
        table is the one of ``state & pre_mask``.
        """
        key = state & self.pre_mask
        found = self._tables.get(key)
        if found is None:
            found = self._compute(key)
            if len(self._tables) >= self.max_entries:
                self._tables.clear()
            self._tables[key] = found
        return found

    def _compute(self, key: State) -> list[float]:
        # Facts are settled in non-decreasing cost, so the last precondition of an operator
        # to be settled has the largest cost: under max nothing needs accumulating, under
        # the sum ``acc`` holds the costs of the preconditions settled before it.
        cost = [INF] * len(self.task.facts)
        heap: list[tuple[float, int]] = []
        for i in indices(key):
            cost[i] = 0.0
            heap.append((0.0, i))
        waiting = self._n_pre[:]
        acc = [0.0] * len(waiting)
        additive = self.combination == 'sum'
        pre_of, add, op_cost = self._pre_of, self._add, self._cost
        for j in self._free:
            c = op_cost[j]
            for a in add[j]:
                if c < cost[a]:
                    cost[a] = c
                    heapq.heappush(heap, (c, a))
        while heap:
            c, i = heapq.heappop(heap)
            if c > cost[i]:
                continue
            for j in pre_of[i]:
                left = waiting[j] - 1
                waiting[j] = left
                if left:
                    if additive:
                        acc[j] += c
                    continue
                nc = acc[j] + c + op_cost[j]
                for a in add[j]:
                    if nc < cost[a]:
                        cost[a] = nc
                        heapq.heappush(heap, (nc, a))
        return cost

    def deleter_cost(self, table: list[float], fact: int) -> float:
        """Cost of making ``fact`` false: its cheapest deleter, preconditions combined."""
        additive = self.combination == 'sum'
        best = INF
        for j in self._deleters[fact]:
            pre = [table[i] for i in self._pre[j]]
            c = self._cost[j] + (sum(pre) if additive else max(pre, default=0.0))
            if c < best:
                best = c
        return best


def relaxed_levels(task: GroundTask, state: State | None = None) -> list[int | None]:
    """First level of each fact in the relaxed planning graph from ``state`` (None: never).

    The graph is expanded until it converges, so the facts with a level are those of its
    final level: h_max with unit costs, and 0 for every fact of the state.
    """
    state = task.init if state is None else state
    table = RelaxedCosts(task, 'max', 1, unit_costs=True).table(state)
    return [0 if state >> i & 1 else None if c == INF else int(c) for i, c in enumerate(table)]
