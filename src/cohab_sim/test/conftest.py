"""Fixtures of cohab_sim's tests: cohab_testing's, the robot plans of section 3, a world runner."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import pytest
from cohab_core.scenario import Scenario, load_scenario
from cohab_core.world_step import StepRecord
from cohab_sim.human_model import HumanModel
from cohab_sim.world import World
from cohab_testing.fixtures import USAR, write
from cohab_testing.paper_plans import PLANS

__all__ = ['USAR', 'usar_scenario', 'write']


Runner = Callable[..., list[StepRecord]]


@pytest.fixture(scope='session')
def usar_scenario() -> Scenario:
    """The bundled section-3 scenario."""
    return load_scenario(USAR)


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
