"""The search backends: Fast Downward and the in-process A* give the same optimal costs.

Checked on every goal of the shipped USAR instances and on random STRIPS tasks, for C(G),
C(G+θ) and C(G−θ); FD's plans are real plans of the right kind. Limits end a search as
unknown with a lower bound, on both backends.
"""

from __future__ import annotations

import math
import random

import pytest
from cohab_core.errors import RecognitionError
from cohab_core.search import HmaxCache, ObservationMode, SearchLimits, astar, compile_query
from cohab_core.task import Fact, GroundTask, Literal, Operator, bits
from cohab_core.transition import run_plan
from cohab_recognition.benchmark import load_instance
from cohab_recognition.compile import embeds, observation_operators
from cohab_recognition.costs import plan_search

from cohab_recognition import fd

needs_fd = pytest.mark.skipif(not fd.available(),
                              reason='no Fast Downward binary (pip package up-fast-downward)')
MODES = tuple(ObservationMode)


def check_plan(task: GroundTask, goal, observed, mode, found) -> None:
    """A found plan reaches the goal, costs what it says and embeds (or avoids) θ."""
    if not found.solved:
        assert not found.plans
        return
    plan = found.plans[0]
    run = run_plan(plan, task.init)
    assert run.ok and task.satisfies(goal, run.final)
    assert sum(op.cost for op in plan) == found.cost
    if mode is ObservationMode.EMBED:
        assert embeds(plan, observed)
    elif mode is ObservationMode.AVOID:
        assert not embeds(plan, observed)


@needs_fd
def test_same_costs_on_the_usar_instances(gr_dir):
    """Every goal of every shipped instance, with and without θ: equal optimal costs."""
    folders = sorted(p for p in gr_dir.iterdir() if (p / 'hyps.dat').is_file())
    assert len(folders) >= 10
    for folder in folders:
        inst = load_instance(folder)
        observed = observation_operators(inst.task, inst.observations)
        cache = HmaxCache(inst.task)
        for h in inst.hypotheses:
            for mode in MODES:
                mine = astar(inst.task, h.goal, observed, mode, cache=cache)
                theirs = fd.fd_search(inst.task, h.goal, observed, mode)
                assert theirs.complete and mine.cost == theirs.cost, (folder.name, h.goal, mode)
                check_plan(inst.task, h.goal, observed, mode, theirs)


def random_task(rng: random.Random, facts: int = 8, ops: int = 14) -> GroundTask:
    """Random STRIPS operators (costs 1-3, some negative preconditions) over ``facts``."""
    names = tuple(Fact(f'f{i}') for i in range(facts))
    operators = []
    for j in range(ops):
        pre = rng.sample(range(facts), rng.randint(0, 2))
        neg = rng.sample([i for i in range(facts) if i not in pre], rng.randint(0, 1))
        add = rng.sample(range(facts), rng.randint(1, 2))
        dele = rng.sample([i for i in range(facts) if i not in add], rng.randint(0, 2))
        operators.append(Operator.make(f'o{j}', (), rng.randint(1, 3), pre, neg, add, dele))
    init = bits(rng.sample(range(facts), rng.randint(1, 3)))
    return GroundTask(names, tuple(operators), init, (), {})


def random_goal(rng: random.Random, task: GroundTask) -> tuple[Literal, ...]:
    """One to three literals, a third of them negative."""
    picked = rng.sample(task.facts, rng.randint(1, 3))
    return tuple(Literal(f, rng.random() > 0.33) for f in picked)


@needs_fd
def test_same_costs_on_random_tasks():
    """60 random tasks, θ from a plan or random operators: equal costs in every mode."""
    rng = random.Random(7)
    compared = solved = 0
    for _ in range(60):
        task = random_task(rng)
        goal = random_goal(rng, task)
        base = astar(task, goal)
        if base.solved and base.plans[0] and rng.random() < 0.7:
            plan = base.plans[0]
            observed = tuple(plan[i] for i in sorted(rng.sample(range(len(plan)),
                                                                rng.randint(1, len(plan)))))
        else:
            observed = tuple(rng.choices(task.operators, k=rng.randint(1, 3)))
        start = None if rng.random() < 0.7 else bits(rng.sample(range(len(task.facts)), 2))
        for mode in MODES:
            mine = astar(task, goal, observed, mode, init=start)
            theirs = fd.fd_search(task, goal, observed, mode, init=start)
            assert mine.complete and theirs.complete
            assert mine.cost == theirs.cost, (task.operators, goal, observed, mode, start)
            if start is None:
                check_plan(task, goal, observed, mode, theirs)
            compared += 1
            solved += theirs.solved
    assert compared == 180 and 0 < solved < compared  # solvable and unsolvable ones seen


def binary_counter(bits_: int) -> GroundTask:
    """Set all bits: op i sets bit i once the lower ones are set and clears them (2^n − 1)."""
    facts = tuple(Fact(f'b{i}') for i in range(bits_))
    ops = tuple(Operator.make(f'set{i}', (), 1, range(i), [i], [i], range(i))
                for i in range(bits_))
    return GroundTask(facts, ops, 0, (), {})


def test_node_limit_gives_a_lower_bound():
    """The in-process A* stopped by its node limit: unknown, bound proven and below C*."""
    task = binary_counter(6)
    goal = tuple(Literal(f) for f in task.facts)
    assert astar(task, goal).cost == 63
    cut = astar(task, goal, limits=SearchLimits(max_nodes=20))
    assert not cut.complete and cut.cost == math.inf and 0 < cut.bound <= 63


@needs_fd
def test_fd_time_limit_is_unknown_with_a_bound():
    """2^18 − 1 steps are far beyond 0.05 s: FD stops, unknown, with its f-layer as bound."""
    task = binary_counter(18)
    goal = tuple(Literal(f) for f in task.facts)
    cut = fd.fd_search(task, goal, limits=SearchLimits(max_seconds=0.05))
    assert not cut.complete and cut.cost == math.inf
    assert 1 <= cut.bound < 2 ** 18
    assert fd.fd_search(binary_counter(4), tuple(Literal(f) for f in binary_counter(4).facts)
                        ).cost == 15


def test_auto_hands_large_searches_on():
    """``auto`` answers small searches in-process and large ones all the same (same cost)."""
    small = binary_counter(4)
    goal = tuple(Literal(f) for f in small.facts)
    assert plan_search(small, goal, planner='auto').cost == 15
    large = binary_counter(12)
    goal = tuple(Literal(f) for f in large.facts)
    found = plan_search(large, goal, planner='auto')
    assert found.complete and found.cost == 2 ** 12 - 1
    assert large.satisfies(goal, run_plan(found.plans[0], large.init).final)


@needs_fd
def test_auto_stops_probing_a_task_once_a_probe_failed(monkeypatch):
    """After one search outgrew the in-process budget, the task's searches go to FD alone."""
    from cohab_recognition import costs

    probes = []
    real_astar = costs.astar

    def counting(*args, **kwargs):
        probes.append(kwargs['limits'].max_nodes)
        return real_astar(*args, **kwargs)

    monkeypatch.setattr(costs, 'astar', counting)
    large = binary_counter(12)
    search = costs.searcher(large, 'auto', SearchLimits())
    everything = tuple(Literal(f) for f in large.facts)
    assert search(everything, (), ObservationMode.ANY).cost == 2 ** 12 - 1
    assert probes == [costs.AUTO_NODES]
    low = tuple(Literal(f) for f in large.facts[:3])
    assert search(low, (), ObservationMode.ANY).cost == 7
    assert probes == [costs.AUTO_NODES]  # FD answered without a probe
    fresh = costs.searcher(large, 'auto', SearchLimits())
    assert fresh(low, (), ObservationMode.ANY).cost == 7
    assert probes == [costs.AUTO_NODES] * 2  # another searcher probes again, and settles


@needs_fd
def test_sas_counter_has_no_way_to_embed_theta_when_avoiding(diamond):
    """G−θ: the counter's values stop at n − 1 and no copy of o_n advances to n."""
    a1 = diamond.operator('a1', ())
    b1 = diamond.operator('b1', ())
    goal = (Literal(Fact('g')),)
    avoid = fd.sas_task(diamond, compile_query(diamond, goal, (a1, b1), ObservationMode.AVOID))
    embed = fd.sas_task(diamond, compile_query(diamond, goal, (a1, b1), ObservationMode.EMBED))
    assert 'Atom explained(1)' in avoid.text and 'Atom explained(2)' not in avoid.text
    assert 'Atom explained(2)' in embed.text
    assert fd.run_downward(avoid, 10).cost == 2  # a2 b2
    assert fd.run_downward(embed, 10).cost == 2  # a1 b1


@needs_fd
def test_fd_refusing_its_input_is_an_error_not_unknown():
    """An input FD cannot read is a RecognitionError naming FD's complaint, never 'unknown'."""
    with pytest.raises(RecognitionError, match='planner fd: Fast Downward failed'):
        fd.run_downward(fd.SasTask('begin_version\n3\nend_version\nnonsense\n', ()), 5)
