"""Fixtures of cohab_core's tests: cohab_testing's, and the USAR model as cohab_core loads it."""

import pytest
from cohab_core.pddl import load_domain, load_problem
from cohab_core.scenario import load_scenario
from cohab_testing.fixtures import USAR, write

__all__ = ['USAR', 'commander_problem', 'usar_domain', 'usar_scenario', 'write']


@pytest.fixture(scope='session')
def usar_scenario():
    """The bundled section-3 scenario."""
    return load_scenario(USAR)


@pytest.fixture(scope='session')
def usar_domain():
    """The USAR domain."""
    return load_domain(USAR / 'domain.pddl')


@pytest.fixture(scope='session')
def commander_problem(usar_domain):
    """The commander's problem as the robot believes it."""
    return load_problem(USAR / 'commander.pddl', usar_domain)
