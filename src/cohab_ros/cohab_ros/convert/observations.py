"""HumanAction and BeliefState <-> Observation and BeliefSnapshot (section 2.1)."""

from __future__ import annotations

import dataclasses
import itertools

from cohab_core.errors import MessageError
from cohab_core.human import BeliefSnapshot, Observation

from cohab_msgs.msg import BeliefState, HumanAction

from .goals import fact_to_msg, facts_from_msgs, hypotheses_from_msgs, hypotheses_to_msgs
from .names import arguments, name


def observation_to_msg(obs: Observation) -> HumanAction:
    """Observation -> HumanAction (header left for the publisher to stamp)."""
    return HumanAction(agent=obs.agent, action=obs.action, arguments=list(obs.args),
                       step=int(obs.step))


def observation_from_msg(msg: HumanAction, where: str = 'HumanAction') -> Observation:
    """HumanAction -> Observation; names are lower-cased, blank names are an error.

    Whether the action and its arguments exist in the human's domain is checked by
    ``HumanBelief.check``, not here.
    """
    agent = name(msg.agent, 'an agent name', f'{where}.agent', blank='empty agent name')
    action = name(msg.action, 'an action name', f'{where}.action')
    return Observation(agent, action, arguments(msg.arguments, f'{where}.arguments'),
                       int(msg.step))


def belief_to_msg(belief: BeliefSnapshot) -> BeliefState:
    """BeliefSnapshot -> BeliefState (header left for the publisher to stamp)."""
    return BeliefState(
        agent=belief.agent,
        state=[fact_to_msg(f) for f in belief.state],
        hypotheses=hypotheses_to_msgs(belief.hypotheses),
        observations=[observation_to_msg(o) for o in belief.observations],
        step=belief.step, heard_step=max(belief.heard_step, belief.step))


class BeliefWriter:
    """BeliefSnapshot -> BeliefState, reusing the HumanActions of the observations sent before.

    A belief's observations only grow, or change at the end; the messages of those that are
    the same objects as in the previous call are kept: their conversion is most of the cost
    of a BeliefState holding thousands of them. Not thread-safe: one writer per publisher.
    """

    def __init__(self) -> None:
        self._sent: list[Observation] = []
        self._msgs: list[HumanAction] = []

    def to_msg(self, belief: BeliefSnapshot) -> BeliefState:
        """BeliefSnapshot -> BeliefState (header left for the publisher to stamp)."""
        observations = belief.observations
        kept = next((i for i, (a, b) in enumerate(zip(self._sent, observations, strict=False))
                     if a is not b), min(len(self._sent), len(observations)))
        self._msgs[kept:] = [observation_to_msg(o) for o in observations[kept:]]
        self._sent = list(observations)
        msg = belief_to_msg(dataclasses.replace(belief, observations=()))
        msg.observations = list(self._msgs)
        return msg


def belief_from_msg(msg: BeliefState, where: str = 'BeliefState') -> BeliefSnapshot:
    """BeliefState -> BeliefSnapshot; ``step`` must be the step of the last observation."""
    agent = name(msg.agent, 'an agent name', f'{where}.agent', blank='empty agent name')
    if not msg.hypotheses:
        raise MessageError(f'{where}.hypotheses: empty hypothesis set')
    observations = tuple(observation_from_msg(o, f'{where}.observations[{i}]')
                         for i, o in enumerate(msg.observations))
    steps = [o.step for o in observations]
    if any(b <= a for a, b in itertools.pairwise(steps)):
        raise MessageError(f'{where}.observations: steps {steps} are not increasing')
    last = steps[-1] if steps else 0
    if msg.step != last:
        raise MessageError(f'{where}.step: {msg.step} but the last observation is at step '
                           f'{last}')
    return BeliefSnapshot(
        agent, facts_from_msgs(msg.state, f'{where}.state'),
        hypotheses_from_msgs(msg.hypotheses, f'{where}.hypotheses'),
        observations, int(msg.step), max(int(msg.heard_step), int(msg.step)))
