r"""The true world of a scenario, stepped on one shared clock (sections 2.1, 2.3, 4.2).

The robot plans against its *belief* about the humans (section 2.1); the simulator keeps what
is actually the case. The world is one ground task over the union of every agent's problem:
the objects and ``:init`` facts of each human's problem and of the robot's, all in the
scenario's one domain. The problems must agree where they overlap (closed world: a problem
that declares every object of a fact and does not list it says it is false), so a medkit in
room2 for the commander and in room3 for the robot is a ``SimulationError`` naming both files.

Stepping. Step t (t = 1, 2, ...) leads from the true state s_{t-1} to s_t, as in the README's
step convention. ``World.step`` takes one action per agent (an agent left out does NOOP) and
applies them *at once in a deterministic order: sorted by agent name* (``commander`` before
``medic`` before ``robot``). Each action is checked against the state left by the agents
before it in that order, so of two agents picking up the same medkit in the same step the
first by name gets it and the second fails, and an agent may use what an earlier one dropped
in the same step. A failed action changes nothing and is reported with its unmet literals
(``unmet (at mk1 room2)``). An agent may only do its own actions: the ground operators that
name it among their arguments and no other agent of the world (``operators_of``).

Demands and conflicts (section 2.3's ξ and usage profiles; section 4.2's F). For a resource
λ of Λ (``ResourceSpec.objects``) an agent α *demands* λ at step t when

1. its action at t has a precondition (positive or negative) or an effect on a fluent of
   Γ(λ) (``ResourceSpec.influenced``, e.g. ``(at mk1 room2)``: the fluents behind the
   fluent profile G^f(t) and the robot's demands h_{f,t} of section 2.4), or on a usage atom
   of λ for α (``ResourceSpec.in_use_by``, e.g. ``(has robot mk1)``: the atoms whose change
   locks or frees λ, the Ω± of constraint (10)) — whether or not the action succeeds; or
2. α holds λ during step t: a usage atom of λ for α holds in s_{t-1} (λ is "in use at some
   moment of step t", the usage profile G^λ(t) of section 2.3, as the README's step
   convention reads it).

Two or more agents demanding one λ at one step is an actual *conflict* (``Conflict``: step,
λ, the agents sorted); F of section 4.2 counts them. Rule 2 is what makes "the commander
reaches for mk1 while the robot carries it" a conflict: the profiles' overlap term
g_{f,t} × G^λ(t) of section 2.4 is about holding, and in the true world two agents can never
hold λ together, only reach for it while the other has it.

Also kept: the holders of each resource after each step (from the in_use atoms; a resource
taken by a fault is held by whoever took it), each agent's own view of the state (the true
facts that are fluents of the agent's own task: the robot's state is given as facts of the
robot's task) and ``reached(agent)``, the agent's goal checked in the true state.

Faults. ``World.take(resource, by=...)`` takes a resource lying in the world out of it (its
Γ(λ) fluents become false; ``by`` names someone who does not act in the world and becomes
its holder), so a later pick-up of it fails. A ``Fault`` list schedules takes at the start of
a step (before the agents act) or with a probability per step, drawn from a
``random.Random(seed)``: the only randomness here, so the same seed and actions give the same
records.
"""

from __future__ import annotations

import random
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from cohab_core.errors import CohabError, SimulationError
from cohab_core.execution import action_text
from cohab_core.loader import AgentFiles, read_domain
from cohab_core.names import load_agent
from cohab_core.pddl import Domain, Problem, ground
from cohab_core.scenario import AgentSpec, ResourceSpec, Scenario, load_scenario
from cohab_core.task import Fact, Goal, GroundTask, Literal, Operator, State, split_top_level
from cohab_core.transition import NOOP, apply, unmet_preconditions
from cohab_core.world_step import (
    SOMEONE,
    ActionOutcome,
    Conflict,
    Fault,
    FaultEvent,
    StepRecord,
)

MAX_STEPS = 1_000_000
"""The longest episode the world runs (world_node's ``max_steps`` bound, ``sim --steps``)."""

Action = tuple[str, Sequence[str]]
"""An action as submitted: schema name and ground arguments, e.g. ``('move', ['robot', ...])``."""

ActionLike = Action | str | Operator | None
"""What ``World.step`` accepts per agent: an Action, ``'(move robot room1 hall1)'``, an
Operator of the world task, or None / ``'noop'`` for NOOP."""

# -- actions ----------------------------------------------------------------------------------
def parse_action(text: str) -> Action | None:
    """Read ``(move robot room1 hall1)`` (or ``move robot room1 hall1``); ``noop`` is None."""
    words = text.strip().strip('()').lower().split()
    if not words:
        raise SimulationError(f'empty action {text!r}')
    if words == [NOOP]:
        return None
    return words[0], tuple(words[1:])


def _action_words(action: ActionLike) -> tuple[str, tuple[str, ...]] | None:
    """(schema, args) lower-cased, or None for NOOP."""
    if action is None:
        return None
    if isinstance(action, Operator):
        return action.schema, action.args
    if isinstance(action, str):
        return parse_action(action)
    schema, args = action
    schema = schema.strip().lower()
    args = tuple(a.strip().lower() for a in args)
    if schema == NOOP and not args:
        return None
    return schema, args


def parse_goal_text(text: str) -> Goal:
    """A goal as ``goal_name`` writes it (``(a x) & (not (b y))``) or comma-separated."""
    parts = [p for p in split_top_level(text, '&,') if p.strip()]
    if not parts:
        raise SimulationError(f'empty goal {text!r}')
    try:
        return tuple(Literal.parse(p) for p in parts)
    except CohabError as err:
        raise SimulationError(f'goal {text!r}: {err}') from None


# -- faults -----------------------------------------------------------------------------------
_FAULT_RE = re.compile(
    r'^take\s+(?P<resource>[^\s()]+)(?:\s+by\s+(?P<by>[^\s()]+))?\s+'
    r'(?:at\s+(?:step\s+)?(?P<step>\d+)|with\s+probability\s+(?P<p>[0-9.eE+-]+))$')


def parse_fault(text: str) -> Fault:
    """Read ``take mk1 [by intruder] at 4`` or ``take mk1 [by X] with probability 0.1``."""
    match = _FAULT_RE.match(text.strip().lower())
    if not match:
        raise SimulationError(f'fault {text!r}: expected "take RESOURCE [by WHO] at STEP" or '
                              '"take RESOURCE [by WHO] with probability P"')
    by = match.group('by') or SOMEONE
    if match.group('step') is not None:
        step = int(match.group('step'))
        if step < 1:
            raise SimulationError(f'fault {text!r}: steps start at 1')
        return Fault(match.group('resource'), by, step)
    try:
        p = float(match.group('p'))
    except ValueError:
        raise SimulationError(f'fault {text!r}: {match.group("p")!r} is not a number') from None
    if not 0.0 < p <= 1.0:
        raise SimulationError(f'fault {text!r}: probability must be in (0, 1]')
    return Fault(match.group('resource'), by, 0, p)


# -- building the world -------------------------------------------------------------------------
@dataclass(frozen=True)
class AgentModel:
    """One agent of the world: its spec, its problem and its own ground task."""

    spec: AgentSpec
    problem: Problem
    task: GroundTask
    human: bool


def _problems(scenario: Scenario, given: Mapping[str, Problem] | None = None,
              ) -> tuple[Domain, list[AgentModel]]:
    """The scenario's one domain and every agent's problem and own task (humans, then robot).

    ``given``: problems already read, by agent, used instead of reading the spec's file (a
    benchmark template whose goal is a placeholder, say); they must be of the same domain.
    """
    specs = [(s, True) for s in scenario.humans]
    if scenario.robot is not None:
        specs.append((scenario.robot, False))
    names = [s.agent for s, _ in specs]
    if len(set(names)) != len(names):
        raise SimulationError(f'agent names must be unique, got {", ".join(names)}',
                              str(scenario.path))
    domains = {Path(s.domain).resolve() for s, _ in specs}
    if len(domains) != 1:
        listed = ', '.join(f'{s.agent}: {s.domain}' for s, _ in specs)
        raise SimulationError(f'the world needs one domain for every agent, got {listed}',
                              str(scenario.path))
    domain = read_domain(domains.pop())
    agents = []
    given = given or {}
    unknown = sorted(set(given) - set(names))
    if unknown:
        raise SimulationError(f'problems given for {", ".join(unknown)}, not agents of the '
                              f'scenario ({", ".join(names)})', str(scenario.path))
    for spec, human in specs:
        problem = given.get(spec.agent)
        files = load_agent(spec) if problem is None else AgentFiles(problem.domain, problem)
        problem = files.problem
        if problem.domain.name != domain.name:
            raise SimulationError(f'problem of {spec.agent!r} is of domain '
                                  f'{problem.domain.name!r}, the world of {domain.name!r}',
                                  problem.path)
        if spec.agent not in problem.objects:
            raise SimulationError(f'agent {spec.agent!r} is not an object of its problem',
                                  problem.path)
        agents.append(AgentModel(spec, problem, files.task, human))
    return domain, agents


def union_problem(domain: Domain, problems: Sequence[Problem]) -> tuple[dict[str, str],
                                                                        tuple[Fact, ...]]:
    """Objects and init facts of the true world: the union of the problems, checked to agree.

    Closed world per problem: a fact whose objects a problem all declares and which its
    ``:init`` does not list is false for it. Two problems disagreeing on a fact, or on the
    type of an object, raise SimulationError naming both files (and the line of the fact).
    """
    objects: dict[str, str] = {}
    declared_in: dict[str, Problem] = {}
    for problem in problems:
        for name, otype in problem.objects.items():
            if name in objects and objects[name] != otype:
                raise SimulationError(
                    f'object {name!r} is a {otype} here but a {objects[name]} in '
                    f'{declared_in[name].path}', problem.path)
            objects.setdefault(name, otype)
            declared_in.setdefault(name, problem)
    for a in problems:
        for b in problems:
            if a is b:
                continue
            known = set(b.objects) | set(domain.constants)
            b_init = set(b.init)
            for fact in a.init:
                if fact in b_init or not all(arg in known for arg in fact.args):
                    continue
                instead = [f for f in b.init if f.predicate == fact.predicate
                           and f.args[:1] == fact.args[:1]]
                there = (', where ' + ', '.join(f'{f} (line {b.lines.get(f, "?")})'
                                                for f in instead) + ' holds') if instead else ''
                raise SimulationError(
                    f'init facts disagree: {fact} holds here but not in {b.path}{there}',
                    a.path, a.lines.get(fact))
    init = tuple(dict.fromkeys(f for p in problems for f in p.init))
    return objects, init


# -- demands ------------------------------------------------------------------------------------
def fact_resources(task: GroundTask, resources: ResourceSpec,
                   agent: str) -> dict[int, str]:
    """Fact index -> the resource λ it belongs to for ``agent``: in Γ(λ) or a usage atom."""
    out: dict[int, str] = {}
    for i, fact in enumerate(task.facts):
        owner = resources.influenced(fact) or resources.in_use_by(fact, agent)
        if owner is not None:
            out[i] = owner
    return out


def usage_masks(task: GroundTask, resources: ResourceSpec, agent: str) -> dict[str, int]:
    """λ -> bit mask of the usage atoms of λ for ``agent`` among the task's fluents."""
    masks = {r: 0 for r in resources.objects}
    for i, fact in enumerate(task.facts):
        owner = resources.in_use_by(fact, agent)
        if owner is not None:
            masks[owner] |= 1 << i
    return masks


def action_demands(op: Operator, owners: Mapping[int, str]) -> frozenset[str]:
    """Rule 1 of the module docstring: resources whose Γ(λ) or usage atoms ``op`` touches.

    ``owners`` is ``fact_resources`` of the acting agent.
    """
    touched = op.pre | op.pre_neg | op.add | op.delete
    return frozenset(owners[i] for i in touched if i in owners)


# -- the world ----------------------------------------------------------------------------------
class World:
    """The true state of a scenario's world, advanced one step of all agents at a time."""

    def __init__(self, scenario: Scenario, *, goals: Mapping[str, Goal | str] | None = None,
                 faults: Iterable[Fault] = (), seed: int = 0,
                 problems: Mapping[str, Problem] | None = None) -> None:
        """The world of ``scenario``; ``problems``: agents' problems already read."""
        self.scenario = scenario
        self.resources = scenario.resources
        self.domain, models = _problems(scenario, problems)
        self._models = {m.spec.agent: m for m in models}
        self.agents: tuple[str, ...] = tuple(sorted(self._models))
        self.humans: tuple[str, ...] = tuple(m.spec.agent for m in models if m.human)
        self.robot: str | None = scenario.robot.agent if scenario.robot else None
        objects, init = union_problem(self.domain, [m.problem for m in models])
        self.task = ground(self.domain, objects, init, (), 'world',
                           any(m.problem.metric for m in models))
        self._goals: dict[str, Goal] = {a: m.problem.goal for a, m in self._models.items()}
        for agent, goal in (goals or {}).items():
            self.set_goal(agent, goal)
        self._owners = {a: fact_resources(self.task, self.resources, a) for a in self.agents}
        self._usage = {a: usage_masks(self.task, self.resources, a) for a in self.agents}
        self._gamma = self._gamma_masks()
        self._ops = {a: self._own_operators(a) for a in self.agents}
        self._ops_sets = {a: frozenset(ops) for a, ops in self._ops.items()}
        self._demands: dict[tuple[str, Operator], frozenset[str]] = {}
        self._planning: dict[str, GroundTask] = {}
        self.seed = seed
        self._fault_plan: tuple[Fault, ...] = tuple(faults)
        for fault in self._fault_plan:
            self._check_fault(fault)
        self.reset()

    def reset(self) -> None:
        """Back to step 0: the initial state, no history, the faults and the RNG as built.

        Goals set with ``set_goal`` stay; an evaluation runs many episodes on one world.
        """
        self._rng = random.Random(self.seed)
        self._faults: list[Fault] = list(self._fault_plan)
        self._taken: dict[str, str] = {}
        self._state: State = self.task.init
        self._step = 0
        self.history: list[StepRecord] = []

    @classmethod
    def load(cls, name_or_path: str | Path, **kwargs: object) -> World:
        """The world of a scenario file or bundled scenario name."""
        return cls(load_scenario(name_or_path), **kwargs)

    # -- state ------------------------------------------------------------------------------
    @property
    def current_step(self) -> int:
        """Steps applied so far: the world is in s_{current_step}."""
        return self._step

    @property
    def state(self) -> State:
        """The true state (a bit set over ``task.facts``)."""
        return self._state

    def facts(self) -> list[Fact]:
        """The fluent facts true now."""
        return self.task.facts_of(self._state)

    def holds(self, fact: Fact | str) -> bool:
        """Truth of a fact now (static facts included)."""
        fact = Fact.parse(fact) if isinstance(fact, str) else fact
        return self.task.holds(Literal(fact), self._state)

    @property
    def conflicts(self) -> tuple[Conflict, ...]:
        """Every conflict so far, in step order."""
        return tuple(c for r in self.history for c in r.conflicts)

    # -- agents -----------------------------------------------------------------------------
    def _model(self, agent: str) -> AgentModel:
        model = self._models.get(agent)
        if model is None:
            raise SimulationError(f'unknown agent {agent!r} (world has: '
                                  f'{", ".join(self.agents)})', str(self.scenario.path))
        return model

    def agent_task(self, agent: str) -> GroundTask:
        """The agent's own task, grounded from its problem file."""
        return self._model(agent).task

    def agent_problem(self, agent: str) -> Problem:
        """The agent's problem file, as read."""
        return self._model(agent).problem

    def view(self, agent: str) -> tuple[Fact, ...]:
        """The agent's own view: true facts that are fluents of its own task, in its order."""
        own = self.agent_task(agent)
        return tuple(f for f in own.facts if self.task.holds(Literal(f), self._state))

    def view_state(self, agent: str) -> State:
        """The agent's own view as a state of its own task (``agent_task``)."""
        return self.agent_task(agent).state_of(self.view(agent))

    def goal(self, agent: str) -> Goal:
        """The agent's goal: its problem's, unless set (a human's real goal)."""
        self._model(agent)
        return self._goals[agent]

    def set_goal(self, agent: str, goal: Goal | str) -> None:
        """Give an agent another goal (e.g. a human's real goal); checked against the world."""
        self._model(agent)
        goal = parse_goal_text(goal) if isinstance(goal, str) else tuple(goal)
        self.check_goal(goal, f'goal of {agent}')
        self._goals[agent] = goal

    def check_goal(self, goal: Goal, where: str = 'goal') -> None:
        """Raise SimulationError unless every literal is over the world's vocabulary."""
        for lit in goal:
            fact = lit.fact
            arity = self.domain.predicates.get(fact.predicate)
            if arity is None:
                raise SimulationError(f'{where}: unknown predicate {fact.predicate!r} in {lit}')
            if len(arity) != len(fact.args):
                raise SimulationError(f'{where}: {fact.predicate!r} takes {len(arity)} '
                                      f'argument(s), given {len(fact.args)} in {lit}')
            for arg in fact.args:
                if arg not in self.task.objects and arg not in self.domain.constants:
                    raise SimulationError(f'{where}: unknown object {arg!r} in {lit}')

    def reached(self, agent: str, goal: Goal | None = None) -> bool:
        """Whether the true state satisfies the agent's goal (or ``goal``)."""
        return self.task.satisfies(self.goal(agent) if goal is None else goal, self._state)

    def operators_of(self, agent: str) -> tuple[Operator, ...]:
        """The agent's own actions: world operators naming it and no other agent."""
        self._model(agent)
        return self._ops[agent]

    def _own_operators(self, agent: str) -> tuple[Operator, ...]:
        others = set(self.agents) - {agent}
        return tuple(op for op in self.task.operators
                     if agent in op.args and not others.intersection(op.args))

    def planning_task(self, agent: str, goal: Goal | None = None) -> GroundTask:
        """The world task with only the agent's operators, from the true state, for a goal.

        What a simulated human plans on: he sees the true state and moves only himself
        (the other agents' facts never change in it).
        """
        base = self._planning.get(agent)
        if base is None:
            base = GroundTask(self.task.facts, self.operators_of(agent), self.task.init, (),
                              self.task.objects, self.task.static, agent)
            self._planning[agent] = base
        return base.with_init(self._state).with_goal(self.goal(agent) if goal is None
                                                      else goal)

    # -- resources --------------------------------------------------------------------------
    def _gamma_masks(self) -> dict[str, int]:
        masks = {r: 0 for r in self.resources.objects}
        for i, fact in enumerate(self.task.facts):
            owner = self.resources.influenced(fact)
            if owner is not None:
                masks[owner] |= 1 << i
        return masks

    def demands(self, agent: str, op: Operator | None) -> frozenset[str]:
        """Rule 1: the resources an action of ``agent`` demands (none for NOOP)."""
        if op is None:
            return frozenset()
        key = (agent, op)
        found = self._demands.get(key)
        if found is None:
            found = self._demands[key] = action_demands(op, self._owners[agent])
        return found

    def holder(self, resource: str, state: State | None = None) -> str:
        """Who holds a resource ('' nobody): an agent by its usage atoms, or a fault's taker."""
        if resource not in self._gamma:
            raise SimulationError(f'unknown resource {resource!r} (resources: '
                                  f'{", ".join(self.resources.objects)})')
        s = self._state if state is None else state
        for agent in self.agents:
            if s & self._usage[agent][resource]:
                return agent
        return self._taken.get(resource, '')

    def holders(self, state: State | None = None) -> dict[str, str]:
        """Every resource's holder ('' nobody), in the scenario's order."""
        return {r: self.holder(r, state) for r in self.resources.objects}

    def take(self, resource: str, by: str = SOMEONE) -> None:
        """Fault hook: someone outside the world takes a resource lying in it.

        Its Γ(λ) fluents become false (it is nowhere) and ``by`` becomes its holder, so
        actions needing it fail. A resource held by an agent, or already taken, cannot be
        taken; ``by`` may not be an agent of the world (it does not act in it).
        """
        holder = self.holder(resource)
        if holder:
            raise SimulationError(f'cannot take {resource}: held by {holder}')
        by = by.strip().lower()
        if not by or by in self.agents:
            raise SimulationError(f'cannot take {resource} by {by!r}: the taker must be '
                                  'someone outside the world (not one of its agents)')
        self._state &= ~self._gamma[resource]
        self._taken[resource] = by

    def _check_fault(self, fault: Fault) -> None:
        if fault.resource not in self._gamma:
            raise SimulationError(f'fault {fault}: unknown resource {fault.resource!r} '
                                  f'(resources: {", ".join(self.resources.objects)})')
        if fault.by in self.agents:
            raise SimulationError(f'fault {fault}: the taker must not be an agent of the world')
        if fault.step < 0 or not 0.0 < fault.probability <= 1.0:
            raise SimulationError(f'fault {fault}: bad step or probability')

    def _fire_faults(self, step: int) -> tuple[FaultEvent, ...]:
        events = []
        for fault in list(self._faults):
            if fault.step:
                due = fault.step == step
            else:
                due = self._rng.random() < fault.probability
            if not due:
                continue
            self._faults.remove(fault)
            try:
                self.take(fault.resource, fault.by)
            except SimulationError as err:
                events.append(FaultEvent(fault, False, err.reason))
            else:
                events.append(FaultEvent(fault, True))
        return tuple(events)

    # -- stepping ---------------------------------------------------------------------------
    def resolve(self, agent: str, action: ActionLike) -> tuple[Operator | None, str]:
        """An agent's action as an operator of the world (None: NOOP) and '' — or a reason.

        The reason is why the action can never be done by the agent here: not an action of
        the world (unknown, wrong arguments, a static precondition false), or another
        agent's action.
        """
        self._model(agent)
        words = _action_words(action)
        if words is None:
            return None, ''
        schema, args = words
        op = self.task.operator(schema, args)
        if op is None:
            return None, (f'no action {action_text(schema, args)} in this world (unknown, or '
                          'a static precondition such as a connection is false)')
        if op not in self._ops_sets[agent]:
            return None, f'{op.label} is not an action of {agent}'
        return op, ''

    def step(self, actions: Mapping[str, ActionLike] | None = None) -> StepRecord:
        """Apply one action per agent (module docstring: order, failures, demands, conflicts)."""
        actions = dict(actions or {})
        unknown = sorted(set(actions) - set(self.agents))
        if unknown:
            raise SimulationError(f'actions for unknown agent(s) {", ".join(unknown)} (world '
                                  f'has: {", ".join(self.agents)})')
        t = self._step + 1
        events = self._fire_faults(t)
        state = self._state
        held = self.holders(state)
        demands: dict[str, set[str]] = {}
        outcomes = []
        for agent in self.agents:  # the deterministic order: sorted by agent name
            for resource, holder in held.items():
                if holder == agent:  # rule 2: holding it during the step
                    demands.setdefault(resource, set()).add(agent)
            submitted = actions.get(agent)
            words = _action_words(submitted)
            if words is None:
                outcomes.append(ActionOutcome(agent, NOOP))
                continue
            op, problem = self.resolve(agent, submitted)
            if problem:
                outcomes.append(ActionOutcome(agent, words[0], words[1], False, (), problem))
                continue
            for resource in self.demands(agent, op):  # rule 1, whether it succeeds or not
                demands.setdefault(resource, set()).add(agent)
            after = apply(state, op)
            if after is None:
                unmet = unmet_preconditions(self.task, op, state)
                reason = 'unmet ' + ', '.join(str(u) for u in unmet)
                outcomes.append(ActionOutcome(agent, op.schema, op.args, False, unmet, reason))
                continue
            state = after
            outcomes.append(ActionOutcome(agent, op.schema, op.args))
        self._state, self._step = state, t
        conflicts = tuple(Conflict(t, r, tuple(sorted(demands[r])))
                          for r in self.resources.objects if len(demands.get(r, ())) >= 2)
        record = StepRecord(t, tuple(outcomes), self.holders(),
                            conflicts, {r: tuple(sorted(a)) for r, a in demands.items()},
                            events)
        self.history.append(record)
        return record

    def replay(self, record: StepRecord) -> StepRecord:
        """Follow another World's step (a replica's view): same actions, same takes.

        The record's step must be the next one. A resource the record shows held by
        someone outside the world that this replica does not know taken was taken by a
        fault at the start of that step: it is taken here first. SimulationError if the
        outcomes or holders then differ (the replica is out of sync).
        """
        if record.step != self._step + 1:
            raise SimulationError(f'replay: step {record.step} after step {self._step} (a gap '
                                  'or a repeat)')
        for resource, holder in record.holders.items():
            if holder and holder not in self.agents and self._taken.get(resource) != holder:
                self.take(resource, holder)
        mine = self.step(record.actions)
        got = {o.agent: o.succeeded for o in mine.outcomes}
        want = {o.agent: o.succeeded for o in record.outcomes}
        if got != want or mine.holders != dict(record.holders):
            raise SimulationError(f'replay of step {record.step}: out of sync (outcomes '
                                  f'{want} vs {got}, holders {record.holders} vs '
                                  f'{mine.holders})')
        return mine


def describe(record: StepRecord) -> str:
    """One line per step: ``03 commander (move ...) ok | robot (pick_up ...) FAILED unmet ..``."""
    parts = []
    for out in record.outcomes:
        status = 'ok' if out.succeeded else f'FAILED {out.reason}'
        parts.append(f'{out.agent} {out.label} {status}')
    text = f'{record.step:02d} ' + ' | '.join(parts)
    for c in record.conflicts:
        text += f' | CONFLICT {c.resource}: {", ".join(c.agents)}'
    return text


__all__ = ['Action', 'ActionLike', 'AgentModel', 'World', 'action_demands', 'describe',
           'fact_resources', 'parse_action', 'parse_fault',
           'parse_goal_text', 'union_problem', 'usage_masks']
