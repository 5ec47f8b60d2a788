"""Fixtures of cohab_belief's tests: cohab_testing's, and the bundled scenario."""

import pytest
from cohab_core.scenario import Scenario, load_scenario
from cohab_testing.fixtures import USAR, write

__all__ = ['USAR', 'usar_scenario', 'write']


@pytest.fixture(scope='session')
def usar_scenario() -> Scenario:
    """The bundled section-3 scenario."""
    return load_scenario(USAR)
