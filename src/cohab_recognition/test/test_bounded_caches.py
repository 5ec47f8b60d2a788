"""The recognizers' caches stay bounded over an endless observation stream."""

from cohab_core.task import parse_goal
from cohab_recognition.costs import MAX_PAIRS, ExactCosts, forget_oldest
from cohab_recognition.fast import FastCosts


def test_forget_oldest_keeps_the_newer_half() -> None:
    cache = {i: i for i in range(10)}
    forget_oldest(cache, 11)
    assert len(cache) == 10
    forget_oldest(cache, 10)
    assert list(cache) == [5, 6, 7, 8, 9]


def stream(task, length: int):
    """θ of ``length`` observations alternating a1/b1 and a2/b2 ... (any operators will do)."""
    ops = task.operators
    return [ops[i % len(ops)] for i in range(length)]


def test_fast_costs_keep_a_bounded_number_of_states(diamond) -> None:
    costs = FastCosts(diamond)
    goal = parse_goal('(g)')
    observed = stream(diamond, 600)
    for n in range(1, 601):
        costs.costs(goal, observed[:n])
    assert len(costs._states) <= 256


def test_exact_costs_keep_a_bounded_number_of_pairs(diamond) -> None:
    costs = ExactCosts(diamond, planner='internal')
    goals = [parse_goal('(g)'), parse_goal('(f)')]
    observed = stream(diamond, MAX_PAIRS)  # two pairs an update: twice the bound
    for n in range(1, MAX_PAIRS + 1):
        pairs = costs.costs_many(goals, observed[:n])
        assert len(pairs) == 2
    assert len(costs._pairs) <= MAX_PAIRS
