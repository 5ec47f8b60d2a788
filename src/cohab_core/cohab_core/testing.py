"""Pytest fixtures shared by the packages' tests: the bundled USAR scenario and a PDDL writer.

Import them into a conftest.py (`from cohab_core.testing import usar_domain, ...`); the
scenario comes from the ament index (package cohab_scenarios), not from a source path.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from cohab_core.pddl import load_domain, load_problem
from cohab_core.scenario import load_scenario, resolve

USAR = resolve('usar').parent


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


@pytest.fixture
def write(tmp_path):
    """Write a text file under tmp_path and return its path."""
    def _write(name: str, text: str) -> Path:
        path = tmp_path / name
        path.write_text(text)
        return path
    return _write
