"""Shared fixtures: the bundled USAR scenario and a writer for small PDDL files."""

from __future__ import annotations

from pathlib import Path

import pytest
from cohab_belief.pddl import load_domain, load_problem
from cohab_belief.scenario import load_scenario

USAR = Path(__file__).resolve().parents[2] / 'cohab_bringup' / 'scenarios' / 'usar'


@pytest.fixture(scope='session')
def usar_scenario():
    """The bundled section-3 scenario, loaded by path (no ament index needed)."""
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
