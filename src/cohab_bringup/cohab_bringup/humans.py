"""Which belief nodes run for a scenario: one per human, each in a namespace of its own.

The multi-human layout of section 2.3 ("notes on usefulness"): every human gets a
belief_node in the namespace ``<base>/<agent>`` with the parameter ``agent: <agent>`` and
its two topics remapped onto the shared ones, so that all of them feed the one
recognition node (``<base>`` = '' for the runner)::

    /commander/belief_node   agent: commander   -r belief/state:=/belief/state
    /medic/belief_node       agent: medic       -r human/observations:=/human/observations

A scenario with a single human run without an explicit agent list keeps the layout of
one belief node in the base namespace (``/belief_node``, agent from the parameters file,
default the scenario's first human), so single-human graphs are unchanged. Used by the
runner (``graph --agents``) and the launch file (``agents:=``); no rclpy here.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass

BELIEF_NODE = 'belief_node'
SHARED_TOPICS = ('belief/state', 'human/observations')
"""The belief node's relative topics, remapped onto the base namespace's."""
_TOKEN = re.compile(r'[A-Za-z_][A-Za-z0-9_]*')


@dataclass(frozen=True)
class BeliefNodeSpec:
    """One belief node: its agent ('' = the node's default), namespace and remappings."""

    agent: str
    namespace: str
    remappings: tuple[tuple[str, str], ...] = ()

    @property
    def name(self) -> str:
        """Fully qualified node name without the leading slash, e.g. ``medic/belief_node``."""
        return f'{self.namespace}/{BELIEF_NODE}'.lstrip('/')

    @property
    def parameters(self) -> dict[str, str]:
        """Parameters set for this node alone (``agent``, when chosen)."""
        return {'agent': self.agent} if self.agent else {}

    def ros_args(self) -> list[str]:
        """The node's namespace and remappings as ROS arguments (``-r ...``).

        ``parameters`` are not among them: a ``-p`` override loses against a
        ``/**/belief_node`` section of a parameters file, so the runner writes them to a
        parameters file keyed by the node's full name instead.
        """
        args = ['-r', f'__ns:={self.namespace}'] if self.namespace else []
        for source, target in self.remappings:
            args += ['-r', f'{source}:={target}']
        return args


def scenario_humans(scenario: str) -> list[str]:
    """The agent names of a scenario's humans; ValueError if it cannot be read."""
    from cohab_core.errors import BeliefModelError
    from cohab_core.scenario import load_scenario

    try:
        return [h.agent for h in load_scenario(scenario).humans]
    except BeliefModelError as err:
        raise ValueError(f'scenario {scenario!r}: {err}') from err


def parse_agents(text: str) -> list[str]:
    """``'commander, medic'`` -> ``['commander', 'medic']``; ValueError on repeats or blanks."""
    names = [n.strip() for n in text.split(',')]
    if not any(names):
        return []
    if not all(names):
        raise ValueError(f'agents {text!r}: empty name')
    repeated = sorted({n for n in names if names.count(n) > 1})
    if repeated:
        raise ValueError(f'agents {text!r}: {", ".join(repeated)} named twice')
    return names


def normalise_namespace(namespace: str) -> str:
    """``''`` or an absolute namespace without a trailing slash (``ns`` -> ``/ns``)."""
    namespace = namespace.strip().strip('/')
    return f'/{namespace}' if namespace else ''


def belief_nodes(humans: Sequence[str], agents: Sequence[str] | None = None,
                 namespace: str = '') -> list[BeliefNodeSpec]:
    """The belief nodes for a scenario's ``humans``; ``agents`` chooses some (None: all).

    ``namespace`` is the base namespace of the graph (where the recognition node runs).
    ValueError for an agent that is not a human of the scenario or not a valid ROS name.
    """
    base = normalise_namespace(namespace)
    if not humans:
        raise ValueError('the scenario has no humans')
    if agents is None:
        if len(humans) == 1:
            return [BeliefNodeSpec('', base)]
        agents = list(humans)
    if not agents:
        raise ValueError('no agents chosen')
    unknown = [a for a in agents if a not in humans]
    if unknown:
        raise ValueError(f'{", ".join(map(repr, unknown))}: not a human of the scenario '
                         f'(humans: {", ".join(humans)})')
    bad = [a for a in agents if not _TOKEN.fullmatch(a)]
    if bad:
        raise ValueError(f'{", ".join(map(repr, bad))}: not usable as a ROS namespace '
                         '(letters, digits and _ only, not starting with a digit)')
    remappings = tuple((topic, f'{base}/{topic}') for topic in SHARED_TOPICS)
    return [BeliefNodeSpec(a, f'{base}/{a}', remappings) for a in agents]
