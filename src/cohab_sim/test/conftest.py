"""Shared fixtures: cohab_core.testing's, the robot plans of section 3, a world runner."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import pytest
from cohab_core.testing import USAR, commander_problem, usar_domain, usar_scenario, write
from cohab_sim.human_model import HumanModel
from cohab_sim.world import StepRecord, World

__all__ = ['USAR', 'commander_problem', 'usar_domain', 'usar_scenario', 'write']

COMPROMISE = [
    'move robot room1 hall1', 'move robot hall1 hall2', 'move robot hall2 hall3',
    'move robot hall3 hall4', 'move_reverse robot hall4 room4', 'move_reverse robot room4 room3',
    'pick_up_medkit robot mk2 room3', 'move robot room3 room4', 'move robot room4 hall4',
    'move_reverse robot hall4 hall3', 'conduct_triage robot hall3', 'drop_off robot mk2 hall3']
"""Section 3.1, T = 12: mk2 from room3."""

OPPORTUNISM = ['noop'] * 13 + [
    'pick_up_medkit robot mk1 room1', 'move robot room1 hall1', 'move robot hall1 hall2',
    'move robot hall2 hall3', 'conduct_triage robot hall3', 'drop_off robot mk1 hall3']
"""Section 3.2, T = 20: wait for the commander to bring mk1 to room1."""

NEGOTIATION = [
    'move robot room1 hall1', 'move robot hall1 hall2', 'move_reverse robot hall2 room2',
    'pick_up_medkit robot mk1 room2', 'move robot room2 hall2', 'move robot hall2 hall3',
    'conduct_triage robot hall3', 'move_reverse robot hall3 hall2',
    'move_reverse robot hall2 room2', 'drop_off robot mk1 room2']
"""Section 3.3, T = 12: mk1 borrowed and returned to room2 ("not use mk1 from 7 to 9")."""

PLANS = {'compromise': COMPROMISE, 'opportunism': OPPORTUNISM, 'negotiation': NEGOTIATION}

Runner = Callable[..., list[StepRecord]]


@pytest.fixture(scope='session')
def robot_plans() -> dict[str, list[str]]:
    """The robot's plans of section 3 in PDDL form, by behaviour."""
    return PLANS


def run_world(world: World, steps: int, scripts: Mapping[str, Sequence[str | None]] | None = None,
              humans: Mapping[str, HumanModel] | None = None) -> list[StepRecord]:
    """Step the world: scripted agents do their lists (then NOOP), humans choose each step."""
    scripts, humans = scripts or {}, humans or {}
    records = []
    for _ in range(steps):
        t = world.current_step + 1
        actions = {a: s[t - 1] if t <= len(s) else None for a, s in scripts.items()}
        for agent, model in humans.items():
            actions[agent] = model.next_action(world.state, t)
        record = world.step(actions)
        for agent, model in humans.items():
            model.outcome(record.outcome(agent).succeeded)
        records.append(record)
    return records


@pytest.fixture
def run() -> Runner:
    """``run(world, steps, scripts={agent: [...]}, humans={agent: HumanModel})``."""
    return run_world
