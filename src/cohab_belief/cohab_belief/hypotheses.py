"""The hypothesis goal set Ψ_α (section 2.2.1): goal extension over a planning graph."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from cohab_core.errors import BeliefModelError
from cohab_core.pddl import Problem, check_literals
from cohab_core.relaxed import relaxed_levels
from cohab_core.task import Fact, Goal, GroundTask, Literal, goal_name, matches, parse_goal
from cohab_core.textfile import read_text


def extend_goal(task: GroundTask, believed: Goal, patterns: Sequence[Fact] = (),
                extra: Goal = ()) -> list[Goal]:
    """Ψ: the believed goal plus one goal per atom of the converged planning graph.

    With ``patterns`` (the domain filter, e.g. ``(conducted_triage commander ?l)``) only
    matching atoms become goals; ``extra`` literals are added to each of them. Goals
    that statics make impossible are left out; the believed goal always comes first.
    """
    levels = relaxed_levels(task)
    goals: list[Goal] = [tuple(believed)] if believed else []
    for i, fact in enumerate(task.facts):
        if levels[i] is None or (patterns and not any(matches(p, fact) for p in patterns)):
            continue
        goal = tuple(dict.fromkeys((Literal(fact), *extra)))
        if task.goal_masks(goal) is not None and goal not in goals:
            goals.append(goal)
    return goals


def load_hypotheses(path: str | Path, problem: Problem) -> list[Goal]:
    """Read a hyps file (one goal a line, comma-separated literals) and check each atom."""
    path = Path(path)
    try:
        lines = read_text(path).splitlines()
    except OSError as err:
        raise BeliefModelError(f'cannot read hypotheses: {err.strerror}', str(path)) from err
    goals: list[Goal] = []
    for number, line in enumerate(lines, start=1):
        if not line.strip():
            continue
        try:
            goal = parse_goal(line)
            check_literals(problem, goal, f'{path}:{number}')
        except BeliefModelError as err:
            raise BeliefModelError(err.reason, str(path), number) from err
        goals.append(goal)
    if not goals:
        raise BeliefModelError('no hypotheses (empty Ψ)', str(path))
    return goals


def priors(goals: Sequence[Goal], spec: str | dict[str, float] = 'uniform') -> list[float]:
    """P(G) for each goal: uniform, or normalised weights keyed by goal text."""
    if not goals:
        raise BeliefModelError('empty hypothesis goal set Ψ')
    if spec == 'uniform':
        return [1.0 / len(goals)] * len(goals)
    names = [goal_name(g) for g in goals]
    canonical = {goal_name(parse_goal(k.replace(' & ', ','))): v for k, v in spec.items()}
    unknown = sorted(set(canonical) - set(names))
    if unknown:
        raise BeliefModelError(f'priors name goals not in Ψ: {"; ".join(unknown)}')
    weights = [float(canonical.get(n, 0.0)) for n in names]
    total = sum(weights)
    if total <= 0:
        raise BeliefModelError('priors sum to zero')
    return [w / total for w in weights]
