"""The public goal-recognition benchmark format (Ramirez & Geffner; Pereira et al.).

An instance is a folder with

- ``domain.pddl``;
- ``template.pddl``: a problem whose goal holds the placeholder ``<HYPOTHESIS>``;
- ``hyps.dat``: Ψ, one goal a line, comma-separated literals;
- ``obs.dat``: θ, one action a line, e.g. ``(move commander room7 hall5)``;
- ``real_hyp.dat`` (optional): the real goal, same format as a line of hyps.dat;
- ``resources.yaml`` (optional, ours): Λ and Γ in the shape of a scenario's
  ``resources:`` block, plus ``agent:`` (the human's name in ``in_use`` patterns). Without it
  Λ is empty and no profiles are produced.

The human (``Instance.agent``) is, in this order: the ``agent`` the caller names (``--human``),
resources.yaml's ``agent:``, else the one object of a type under ``agent`` that the
observations and the hypotheses name (those both name first, then either), else the
problem's name (a label: the suite's domains have no agents). Several candidates is an error
asking for the name.

Every input problem is a RecognitionError that leads with ``file:line:``. This module
also writes instances, and makes them by simulating an optimal plan toward a real goal
(the evaluation of section 4: 1-5 observations, |Ψ| = 2..11).
"""

from __future__ import annotations

import random
import re
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

from cohab_belief.hypotheses import load_hypotheses, priors
from cohab_core.errors import BeliefModelError, RecognitionError
from cohab_core.human import Hypothesis, Observation, check_action
from cohab_core.pddl import Domain, Problem, check_literals, ground, load_domain, load_problem
from cohab_core.scenario import ResourceSpec
from cohab_core.search import HmaxCache, astar
from cohab_core.task import Fact, Goal, GroundTask, Literal, goal_name, parse_goal, parse_pattern
from cohab_core.textfile import check_path, read_text, read_yaml, shown

PLACEHOLDER = '<HYPOTHESIS>'

USAR_LOCATIONS = ('room1', 'room2', 'room3', 'room4', 'room5', 'room6', 'room7',
                  'hall1', 'hall2', 'hall3', 'hall4', 'hall5')
"""The locations of the USAR world where a triage goal can be (section 4)."""


def triage_goals(agent: str = 'commander') -> list[Goal]:
    """The USAR candidate goals: triage somewhere, ending without a medkit (section 4)."""
    free = Literal(Fact('has_medkit', (agent,)), False)
    return [(Literal(Fact('conducted_triage', (agent, loc))), free) for loc in USAR_LOCATIONS]


@dataclass(frozen=True)
class Instance:
    """A loaded benchmark instance."""

    folder: Path
    domain: Domain
    problem: Problem
    task: GroundTask
    hypotheses: tuple[Hypothesis, ...]
    observations: tuple[Observation, ...]
    real_goal: Goal | None
    resources: ResourceSpec
    agent: str


def load_template(path: Path, domain: Domain) -> Problem:
    """The template problem with an empty goal in place of ``<HYPOTHESIS>``."""
    try:
        text = read_text(path)
    except OSError as err:
        raise RecognitionError(f'cannot read template: {err.strerror}', str(path)) from err
    if PLACEHOLDER not in text:
        raise RecognitionError(f'no {PLACEHOLDER} placeholder in the goal', str(path))
    try:
        return load_problem(path, domain, text.replace(PLACEHOLDER, ''))
    except BeliefModelError as err:
        raise RecognitionError(err.reason, err.path, err.line) from err


MAX_OBSERVATIONS = 100_000
"""Most observations an obs.dat may hold (the exact method takes far fewer:
``pipeline.MAX_EXACT_OBSERVATIONS``)."""


def load_observations(path: Path, problem: Problem, agent: str) -> tuple[Observation, ...]:
    """θ from obs.dat, each action checked by ``check_action`` (name, arity, object types).

    At most MAX_OBSERVATIONS: the first line past them is an error.
    """
    try:
        lines = read_text(path).splitlines()
    except OSError as err:
        raise RecognitionError(f'cannot read observations: {err.strerror}', str(path)) from err
    if len(lines) > MAX_OBSERVATIONS:  # counted before any is parsed
        count = 0
        for number, line in enumerate(lines, start=1):
            text = line.strip()
            count += bool(text) and not text.startswith(';')
            if count > MAX_OBSERVATIONS:
                raise RecognitionError(f'more than {MAX_OBSERVATIONS} observations (the most '
                                       'obs.dat may hold)', str(path), number)
    out = []
    for number, line in enumerate(lines, start=1):
        text = line.strip()
        if not text or text.startswith(';'):
            continue
        if not re.fullmatch(r'\(\s*[^()\s]+(\s+[^()\s]+)*\s*\)', text):
            raise RecognitionError(f'expected an action "(name arg ...)", found {text!r}',
                                   str(path), number)
        obs = Observation.parse(agent, text, len(out) + 1)
        try:
            check_action(problem, obs)
        except BeliefModelError as err:
            raise RecognitionError(err.reason, str(path), number) from err
        out.append(obs)
    return tuple(out)


def load_real_goal(path: Path, problem: Problem) -> Goal:
    """The real goal from real_hyp.dat (its first non-empty line)."""
    try:
        lines = read_text(path).splitlines()
    except OSError as err:
        raise RecognitionError(f'cannot read real goal: {err.strerror}', str(path)) from err
    for number, line in enumerate(lines, start=1):
        if line.strip():
            try:
                goal = parse_goal(line)
                check_literals(problem, goal, str(path))
            except BeliefModelError as err:
                raise RecognitionError(err.reason, str(path), number) from err
            return goal
    raise RecognitionError('empty real goal', str(path))


def load_resources(path: Path, default_agent: str | None = None,
                   ) -> tuple[ResourceSpec, str | None]:
    """Λ, Γ, the "in use" atoms and ``agent:`` (default ``default_agent``) from resources.yaml.

    An absent file: no resources.
    """
    if not path.is_file():
        return ResourceSpec(), default_agent
    try:
        data = read_yaml(path) or {}
    except BeliefModelError as err:
        raise RecognitionError(err.reason, err.path, err.line) from err
    except OSError as err:
        raise RecognitionError(f'cannot read resources: {err.strerror}', str(path)) from err
    if not isinstance(data, dict):
        raise RecognitionError('expected a mapping with objects, influences, in_use', str(path))
    fields = {}
    for key in ('objects', 'influences', 'in_use'):
        value = data.get(key, [])
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            raise RecognitionError(f'{key}: expected a list of strings', str(path))
        fields[key] = tuple(value)
    for key in ('influences', 'in_use'):
        for i, text in enumerate(fields[key]):
            try:
                parse_pattern(text.replace('{resource}', 'x'))
            except BeliefModelError as err:
                raise RecognitionError(f'{key}[{i}]: {err}', str(path)) from err
    agent = data.get('agent', default_agent)
    if agent is not None and (not isinstance(agent, str) or not agent):
        raise RecognitionError('agent: expected a name', str(path))
    return ResourceSpec(fields['objects'], fields['influences'], fields['in_use']), agent


AGENT_TYPE = 'agent'
"""The type whose objects can be the observed human."""


def _agents_named(problem: Problem, names: Sequence[str]) -> set[str]:
    """The objects among ``names`` whose type is under ``agent``."""
    out = set()
    for name in names:
        kind = problem.object_type(name)
        if kind is not None and problem.domain.is_subtype(kind, AGENT_TYPE):
            out.add(name)
    return out


def instance_agent(problem: Problem, goals: Sequence[Goal],
                   observations: Sequence[Observation], given: str | None = None,
                   where: str = '') -> str:
    """The observed human: ``given`` (checked), else the agent θ and Ψ name (module docstring)."""
    if given is not None:
        if problem.object_type(given) is None:
            raise RecognitionError(f'human {given!r} is not an object of the problem',
                                   problem.path)
        return given
    by_obs = _agents_named(problem, [a for o in observations for a in o.args])
    by_goals = _agents_named(problem, [a for g in goals for lit in g for a in lit.fact.args])
    for found in (by_obs & by_goals, by_obs | by_goals):
        if len(found) == 1:
            return next(iter(found))
        if len(found) > 1:
            raise RecognitionError(f'the observations and hypotheses name several agents '
                                   f'({", ".join(sorted(found))}): give the human by name '
                                   '(--human NAME)', where)
    return problem.name


def same_goal(a: Goal, b: Goal) -> bool:
    """Goals as sets of literals."""
    return set(a) == set(b)


def load_instance(folder: str | Path, agent: str | None = None) -> Instance:
    """Read and check a benchmark instance folder; ``agent``: the human (module docstring)."""
    try:
        folder = check_path(folder, 'instance folder')
        check_path(folder / 'resources.yaml')  # the longest name read in it
        is_folder = folder.is_dir()
        missing = [name for name in ('domain.pddl', 'template.pddl', 'hyps.dat', 'obs.dat')
                   if not (folder / name).is_file()]
    except BeliefModelError as err:
        raise RecognitionError(err.reason, err.path) from err
    except OSError as err:
        raise RecognitionError(f'cannot read instance folder: {err.strerror}',
                               shown(folder)) from err
    if not is_folder:
        raise RecognitionError('not a folder', str(folder))
    if missing:
        raise RecognitionError(f'missing {missing[0]}', str(folder))
    try:
        domain = load_domain(folder / 'domain.pddl')
    except BeliefModelError as err:
        raise RecognitionError(err.reason, err.path, err.line) from err
    problem = load_template(folder / 'template.pddl', domain)
    try:
        goals = load_hypotheses(folder / 'hyps.dat', problem)
    except BeliefModelError as err:
        raise RecognitionError(err.reason, err.path, err.line) from err
    resources, declared = load_resources(folder / 'resources.yaml')
    observations = load_observations(folder / 'obs.dat', problem, '')
    agent = instance_agent(problem, goals, observations, agent if agent is not None
                           else declared, str(folder))
    observations = tuple(replace(o, agent=agent) for o in observations)
    real = None
    if (folder / 'real_hyp.dat').is_file():
        real = load_real_goal(folder / 'real_hyp.dat', problem)
        listed = next((g for g in goals if same_goal(real, g)), None)
        if listed is None:
            raise RecognitionError(f'the real goal {goal_name(real)} is not in hyps.dat',
                                   str(folder / 'real_hyp.dat'), 1)
        real = listed
    try:
        # FD needs a goal to normalise; any goal of Ψ will do (grounding is goal-free).
        task = ground(domain, problem.objects, problem.init, goals[0], problem.name,
                      problem.metric)
    except BeliefModelError as err:
        raise RecognitionError(err.reason, err.path, err.line) from err
    hyps = tuple(Hypothesis(g, p) for g, p in zip(goals, priors(goals), strict=True))
    return Instance(folder, domain, problem, task, hyps, observations, real, resources, agent)


# -- writing and generating -----------------------------------------------------------
def goal_line(goal: Goal) -> str:
    """A goal in hyps.dat form."""
    return ','.join(str(lit) for lit in goal)


def write_instance(folder: str | Path, domain_text: str, template_text: str,
                   goals: Sequence[Goal], observations: Sequence[str], real: Goal | None,
                   resources_text: str | None = None) -> Path:
    """Write the files of an instance folder."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    (folder / 'domain.pddl').write_text(domain_text)
    (folder / 'template.pddl').write_text(template_text)
    (folder / 'hyps.dat').write_text(''.join(goal_line(g) + '\n' for g in goals))
    (folder / 'obs.dat').write_text(''.join(o + '\n' for o in observations))
    if real is not None:
        (folder / 'real_hyp.dat').write_text(goal_line(real) + '\n')
    if resources_text is not None:
        (folder / 'resources.yaml').write_text(resources_text)
    return folder


@dataclass(frozen=True)
class Generated:
    """A generated recognition problem: Ψ, the real goal and θ (a prefix of its plan)."""

    goals: tuple[Goal, ...]
    real: Goal
    observations: tuple[str, ...]


class OptimalPlans:
    """Up to 8 optimal plans of each goal of one task, searched once per goal."""

    def __init__(self, task: GroundTask) -> None:
        self.task = task
        self._cache = HmaxCache(task)
        self._plans: dict[Goal, tuple] = {}

    def __call__(self, goal: Goal) -> tuple:
        """The goal's optimal plans (none: unsolvable)."""
        plans = self._plans.get(goal)
        if plans is None:
            found = astar(self.task, goal, max_plans=8, cache=self._cache)
            plans = self._plans[goal] = tuple(found.plans) if found.solved else ()
        return plans


def generate(task: GroundTask, candidates: Sequence[Goal], size: int, observations: int,
             rng: random.Random, plans: OptimalPlans | None = None) -> Generated:
    """Ψ, a real goal in it and θ, drawn as in section 4.

    Ψ: ``size`` random solvable candidates; the real goal: one of them at random; θ: the
    first ``observations`` actions of one of its optimal plans (at random among up to 8).
    ``plans`` (of ``task``) keeps the searches for the next draw.
    """
    plans = OptimalPlans(task) if plans is None else plans
    solvable = [g for g in candidates if plans(g)]
    if size > len(solvable):
        raise RecognitionError(f'|Ψ| = {size} but only {len(solvable)} solvable candidates')
    goals = tuple(rng.sample(solvable, size))
    real = rng.choice(goals)
    plan = rng.choice(plans(real))
    return Generated(goals, real, tuple(op.label for op in plan[:observations]))
