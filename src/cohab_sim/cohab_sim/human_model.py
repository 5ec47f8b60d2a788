"""A simulated human: an optimal plan for his real goal, or a script, and a negotiation policy.

The robot only *believes* the human's goal (section 2.1) and predicts his plans from it
(section 2.2); the simulated human has a *real* goal (by default the believed one of his
problem file) and follows an optimal plan for it, computed by cohab_core.search's A* on
``World.planning_task``: the true state, only his own actions. Like the plans the robot
predicts for him, his plan ignores the robot: he does its next action each step without
looking ahead, so reaching for a medkit the robot carries is an actual conflict (a failed
action in the world's record, section 4.2's F). After a failed action he re-plans from the
true state (the robot may have mk1, a fault may have taken it); he also plans when he has
no plan left while his goal does not hold, and does NOOP once it holds or while no plan
exists. A *scripted* human does the listed actions instead, one per step (a failed one is
not retried), and NOOP after the list; he never re-plans.

Negotiation (section 3.3). A request "Can you please not use mk1 from step 7 to 9?" is
answered by a policy: ``yes``, ``no`` or a probability p of yes, drawn from a
``random.Random(seed)`` (the same seed and requests give the same answers). On yes he
avoids the resource in the asked steps: when his next action would demand it (rule 1 of
``cohab_sim.world``: a precondition or effect on a fluent of Γ(λ) or on his usage atom of λ)
at an asked step, he waits (NOOP) and tries again the next step; when the interval is over he
goes on, re-planning from the true state if the rest of his plan no longer reaches his goal
from it (``transition.run_plan``). An action on a resource he already holds is not postponed:
waiting would only keep it from the robot longer. On no his plan stays as it was.

Steps are the world's (the shared step clock): ``next_action(state, step)`` chooses the
action for step ``step``, to be applied to ``state`` = s_{step-1}; ``outcome(succeeded)``
tells him whether it was done, and only then does his plan advance.
"""

from __future__ import annotations

import random
from collections.abc import Sequence
from dataclasses import dataclass

from cohab_core.errors import SimulationError
from cohab_core.plan import NegotiationAnswer, NegotiationRequest
from cohab_core.scenario import ResourceSpec
from cohab_core.search import DEFAULT_LIMITS, SearchLimits, astar
from cohab_core.task import Goal, GroundTask, Operator, State, goal_name
from cohab_core.transition import run_plan

from .world import ActionLike, World, action_demands, fact_resources, usage_masks


@dataclass(frozen=True, slots=True)
class AcceptPolicy:
    """How a human answers negotiation requests: yes with ``probability``."""

    probability: float = 1.0

    @classmethod
    def parse(cls, value: str | float) -> AcceptPolicy:
        """``yes``, ``no``, or a probability of yes in [0, 1] (a number or its text)."""
        if isinstance(value, str):
            text = value.strip().lower()
            if text in ('yes', 'true', 'always'):
                return cls(1.0)
            if text in ('no', 'false', 'never'):
                return cls(0.0)
            try:
                value = float(text)
            except ValueError:
                raise SimulationError(f'accept: {value!r} is not yes, no or a probability in '
                                      '[0, 1]') from None
        p = float(value)
        if not 0.0 <= p <= 1.0:
            raise SimulationError(f'accept: probability {p!r} is not in [0, 1]')
        return cls(p)

    def __str__(self) -> str:
        return {1.0: 'yes', 0.0: 'no'}.get(self.probability, f'{self.probability:g}')


ACCEPT_ALWAYS = AcceptPolicy(1.0)
"""Say yes to every request."""


class HumanModel:
    """One simulated human: chooses his action for each step of the world."""

    def __init__(self, agent: str, task: GroundTask, resources: ResourceSpec, *,
                 goal: Goal | None = None, script: Sequence[Operator | None] | None = None,
                 policy: AcceptPolicy = ACCEPT_ALWAYS, seed: int = 0,
                 limits: SearchLimits = DEFAULT_LIMITS) -> None:
        """Plan on ``task`` (his actions only; its init is ignored) for ``goal`` or a script.

        ``goal`` defaults to the task's goal; with ``script`` the goal is only reported.
        """
        self.agent = agent
        self.task = task
        self.goal: Goal = tuple(task.goal if goal is None else goal)
        self.script: list[Operator | None] | None = None if script is None else list(script)
        self.policy = policy
        self.limits = limits
        self._rng = random.Random(seed)
        self._owners = fact_resources(task, resources, agent)
        self._usage = usage_masks(task, resources, agent)
        self.accepted: list[NegotiationRequest] = []
        self.answers: list[tuple[NegotiationRequest, NegotiationAnswer]] = []
        self._plan: list[Operator] = []
        self._failed = False
        self._waited = False
        self._pending: Operator | None = None
        self._consume = False
        self.reason = 'not started'
        self.replans = 0

    @classmethod
    def for_world(cls, world: World, agent: str, *, goal: Goal | str | None = None,
                  script: Sequence[ActionLike] | None = None,
                  accept: AcceptPolicy | str | float = 'yes', seed: int = 0,
                  limits: SearchLimits = DEFAULT_LIMITS) -> HumanModel:
        """A human of ``world`` with real goal ``goal`` (text or literals; default: the world's).

        A given goal also becomes the world's goal of the agent (``World.reached``).

        Script entries are actions as ``World.step`` takes them (None / 'noop': NOOP); an
        entry that is not one of his actions in this world raises SimulationError.
        """
        if agent not in world.humans:
            raise SimulationError(f'{agent!r} is not a human of the world (humans: '
                                  f'{", ".join(world.humans)})')
        if goal is not None:
            world.set_goal(agent, goal)
        ops = None
        if script is not None:
            ops = []
            for i, entry in enumerate(script):
                op, problem = world.resolve(agent, entry)
                if problem:
                    raise SimulationError(f'script[{i}]: {problem}')
                ops.append(op)
        policy = accept if isinstance(accept, AcceptPolicy) else AcceptPolicy.parse(accept)
        return cls(agent, world.planning_task(agent), world.resources, script=ops,
                   policy=policy, seed=seed, limits=limits)

    # -- the plan ---------------------------------------------------------------------------
    @property
    def plan(self) -> tuple[Operator | None, ...]:
        """What he means to do from now on: the rest of his plan, or of his script."""
        return tuple(self.script) if self.script is not None else tuple(self._plan)

    def _plan_applies(self, state: State) -> bool:
        run = run_plan(self._plan, state)
        return run.ok and self.task.satisfies(self.goal, run.final)

    def _replan(self, state: State, why: str) -> bool:
        """A new optimal plan from the true state; False (and NOOP's reason) if none."""
        found = astar(self.task, self.goal, init=state, limits=self.limits)
        self._plan = list(found.plans[0]) if found.solved else []
        self._failed = False
        self.replans += 1
        if not found.solved:
            self.reason = f'{why}; no plan for {goal_name(self.goal)} from the true state'
            return False
        self.reason = f'{why}: planned {len(self._plan)} actions'
        return True

    def next_action(self, state: State, step: int) -> Operator | None:
        """His action for step ``step`` from the true state s_{step-1} (None: NOOP).

        ``reason`` says why (following the plan or script, waiting, goal reached, no plan).
        """
        self._pending = None
        self._consume = False
        if self.script is not None:
            if not self.script:
                self.reason = 'script done'
                return None
            op = self.script[0]
            self.reason = 'following the script'
            if op is None:
                self._consume = True
                self.reason = 'scripted noop'
                return None
        else:
            if self.task.satisfies(self.goal, state):
                self.reason = f'goal reached: {goal_name(self.goal)}'
                return None
            if not self._plan or self._failed:
                why = ('the last action failed' if self._failed
                       else 'plan done, goal not reached' if self.replans else 'start')
                if not self._replan(state, why):
                    return None
            else:
                self.reason = 'following the plan'
            op = self._plan[0]
        wait = self._blocking(op, state, step)
        if wait is None and self._waited and self.script is None:
            # the asked interval is over: go on, re-planning if the plan no longer applies
            self._waited = False
            if not self._plan_applies(state):
                if not self._replan(state, 'the plan no longer applies after waiting'):
                    return None
                op = self._plan[0]
                wait = self._blocking(op, state, step)
        if wait is not None:
            self._waited = True
            self.reason = f'waiting: asked to {wait}'
            return None
        self._waited = False
        self._pending = op
        self._consume = self.script is not None
        return op

    def _blocking(self, op: Operator, state: State, step: int) -> NegotiationRequest | None:
        """The accepted request that makes him postpone ``op`` at ``step``, if any."""
        demanded = action_demands(op, self._owners)
        for request in self.accepted:
            if (request.resource in demanded and request.covers(step)
                    and not state & self._usage.get(request.resource, 0)):
                return request
        return None

    def outcome(self, succeeded: bool) -> None:
        """Whether the action ``next_action`` chose was done; his plan advances if so.

        A script advances either way (each entry is one step's attempt) unless he waited;
        after a NOOP of his own (waiting, goal reached, no plan) nothing changes.
        """
        if self.script is not None:
            if self._consume and self.script:
                self.script.pop(0)
        elif self._pending is not None:
            if not succeeded:
                self._failed = True  # re-plan from the true state before the next step
            elif self._plan and self._plan[0] is self._pending:
                self._plan.pop(0)
        self._pending = None
        self._consume = False

    # -- negotiation ------------------------------------------------------------------------
    def answer(self, request: NegotiationRequest) -> NegotiationAnswer:
        """Answer a request by the policy (one seeded draw per request; a repeat, the same)."""
        for asked, given in self.answers:
            if asked == request:
                return given
        draw = self._rng.random()
        accepted = draw < self.policy.probability
        if accepted:
            self.accepted.append(request)
            answer = NegotiationAnswer(True, f'ok, I will {request.promise}')
        else:
            answer = NegotiationAnswer(False, f'sorry, I need {request.resource}')
        self.answers.append((request, answer))
        return answer


__all__ = ['ACCEPT_ALWAYS', 'AcceptPolicy', 'HumanModel']
