"""What the robot knows of a human, as core values: observed actions, Ψ with priors, a belief.

These are the types that cross package boundaries (belief -> recognition, messages <-> core),
so they live in the model core; building Ψ and progressing a belief are cohab_belief's job.
"""

from __future__ import annotations

from dataclasses import dataclass

from .errors import BeliefModelError
from .pddl import ActionSchema, Problem
from .task import Fact, Goal, goal_name


@dataclass(frozen=True, slots=True)
class Observation:
    """One observed action of a human: ``(move commander room8 room5)`` at ``step``."""

    agent: str
    action: str
    args: tuple[str, ...]
    step: int = 0

    @property
    def label(self) -> str:
        """PDDL form of the observed action."""
        return '(' + ' '.join((self.action, *self.args)) + ')'

    @classmethod
    def parse(cls, agent: str, text: str, step: int = 0) -> Observation:
        """Read ``(action arg ...)`` as in obs.dat files."""
        words = text.strip().strip('()').lower().split()
        if not words:
            raise BeliefModelError(f'empty observation {text!r}')
        return cls(agent, words[0], tuple(words[1:]), step)


def check_action(problem: Problem, obs: Observation) -> None:
    """Raise BeliefModelError (no location) unless ``obs`` is an action of the problem's domain.

    Checks the action's name, its arity and the type of each argument object; an action
    defined several times (variants) needs its arguments to fit one of the definitions.
    """
    domain = problem.domain
    schema = domain.actions.get(obs.action)
    if schema is None:
        known = ', '.join(sorted(domain.actions))
        raise BeliefModelError(f'unknown action {obs.action!r} (domain {domain.name!r} '
                               f'has: {known})')
    if len(obs.args) != len(schema.parameters):
        raise BeliefModelError(f'action {obs.action!r} takes {len(schema.parameters)} '
                               f'argument(s), given {len(obs.args)}')
    for arg in obs.args:
        if problem.object_type(arg) is None:
            raise BeliefModelError(f'unknown object {arg!r}')
    problems = [_misfit(problem, obs, s) for s in domain.variants.get(obs.action, (schema,))]
    if all(problems):
        raise BeliefModelError(problems[0])


def _misfit(problem: Problem, obs: Observation, schema: ActionSchema) -> str:
    """Why the arguments do not fit one definition of the action ('' if they do)."""
    domain = problem.domain
    for arg, (var, ptype) in zip(obs.args, schema.parameters, strict=True):
        otype = problem.object_type(arg)
        if not domain.is_subtype(otype, ptype):
            return f'{arg!r} is a {otype}, parameter {var} of {obs.action!r} needs a {ptype}'
    return ''


@dataclass(frozen=True, slots=True)
class Hypothesis:
    """A goal G in Ψ_α with its prior P(G)."""

    goal: Goal
    prior: float

    @property
    def name(self) -> str:
        """Canonical text of the goal."""
        return goal_name(self.goal)


@dataclass(frozen=True)
class BeliefSnapshot:
    """What a BeliefState message carries: the believed state of one human at ``step``."""

    agent: str
    state: tuple[Fact, ...]
    hypotheses: tuple[Hypothesis, ...]
    observations: tuple[Observation, ...]
    step: int
    heard_step: int = 0
    """The newest step of any observation received, applied or not (>= ``step``)."""
