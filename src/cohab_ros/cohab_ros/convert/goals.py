"""GroundAtom, GoalLiteral, Goal and GoalDistribution <-> facts, goals and posteriors."""

from __future__ import annotations

from collections.abc import Iterable, Sequence

from cohab_core.errors import MessageError
from cohab_core.human import Hypothesis
from cohab_core.task import Fact, Goal, Literal, goal_name

from cohab_msgs.msg import Goal as GoalMsg
from cohab_msgs.msg import GoalDistribution, GoalLiteral, GroundAtom

from .names import MAX_ATOMS, arguments, bounded, fraction, name


def fact_to_msg(fact: Fact) -> GroundAtom:
    """Fact -> GroundAtom."""
    return GroundAtom(predicate=fact.predicate, arguments=list(fact.args))


def fact_from_msg(msg: GroundAtom, where: str = 'GroundAtom') -> Fact:
    """GroundAtom -> Fact; a bad name is an error naming ``where``."""
    predicate = name(msg.predicate, 'a predicate name', f'{where}.predicate')
    return Fact(predicate, arguments(msg.arguments, f'{where}.arguments'))


def facts_from_msgs(msgs: Sequence[GroundAtom], where: str) -> tuple[Fact, ...]:
    """GroundAtom[] (at most MAX_ATOMS) -> facts."""
    bounded(msgs, MAX_ATOMS, where, 'atoms')
    return tuple(fact_from_msg(a, f'{where}[{i}]') for i, a in enumerate(msgs))


def goal_to_msg(goal: Goal, probability: float) -> GoalMsg:
    """A conjunctive goal and its probability -> Goal."""
    return GoalMsg(name=goal_name(goal), probability=float(probability),
                   literals=[GoalLiteral(atom=fact_to_msg(lit.fact), negated=not lit.positive)
                             for lit in goal])


def goal_from_msg(msg: GoalMsg, where: str = 'Goal') -> tuple[Goal, float]:
    """Goal -> (conjunction of literals, probability)."""
    if not msg.literals:
        raise MessageError(f'{where}.literals: empty goal')
    bounded(msg.literals, MAX_ATOMS, f'{where}.literals', 'literals')
    goal = tuple(Literal(fact_from_msg(lit.atom, f'{where}.literals[{i}].atom'), not lit.negated)
                 for i, lit in enumerate(msg.literals))
    return goal, fraction(msg.probability, f'{where}.probability')


def hypotheses_to_msgs(hypotheses: Iterable[Hypothesis]) -> list[GoalMsg]:
    """Ψ with priors -> Goal[]."""
    return [goal_to_msg(h.goal, h.prior) for h in hypotheses]


def hypotheses_from_msgs(msgs: Sequence[GoalMsg],
                         where: str = 'hypotheses') -> tuple[Hypothesis, ...]:
    """Goal[] -> Ψ with priors."""
    return tuple(Hypothesis(*goal_from_msg(m, f'{where}[{i}]')) for i, m in enumerate(msgs))


def goal_distribution_to_msg(agent: str, posterior: Iterable[tuple[Goal, float]], *,
                             observations: int, method: str, beta: float) -> GoalDistribution:
    """A human's goal posterior P(G | O) -> GoalDistribution (header left to stamp)."""
    return GoalDistribution(agent=agent, observation_count=int(observations), method=method,
                            beta=float(beta),
                            goals=[goal_to_msg(goal, p) for goal, p in posterior])


def goal_distribution_from_msg(msg: GoalDistribution, where: str = 'GoalDistribution'
                               ) -> tuple[str, tuple[tuple[Goal, float], ...]]:
    """GoalDistribution -> (agent, its goals with their posteriors)."""
    agent = name(msg.agent, 'an agent name', f'{where}.agent')
    return agent, tuple(goal_from_msg(g, f'{where}.goals[{i}]') for i, g in enumerate(msg.goals))
