"""Pytest configuration of every test run (``make test``, colcon test, ``./cohab pytest``).

- Hypothesis profiles: ``ci`` (the default: 200 examples a property, derandomised, so a run
  is repeatable) and ``fuzz`` (``make fuzz``: 1,000 examples a property, fresh seeds, failures
  kept in ``.hypothesis`` and replayed first). ``COHAB_HYPOTHESIS=fuzz`` chooses the second.
  Every regression example found so far stays an explicit ``@example`` of its test.
- Markers: ``ros`` (the test starts a DDS graph: nodes, processes of the workspace, a probe
  node) and ``slow`` (longer than about half a minute). ``make test-fast`` runs the others.
- A run that selects tests by marker and finds none in a package is not a failure (exit
  status 5 becomes 0): ``make test`` runs each package twice, once per marker set.
"""

from __future__ import annotations

import os

import pytest
from hypothesis import settings

PROFILES = {'ci': dict(max_examples=200, derandomize=True, database=None),
            'fuzz': dict(max_examples=1000, derandomize=False)}
settings.register_profile('ci', deadline=None, **PROFILES['ci'])
settings.register_profile('fuzz', deadline=None, **PROFILES['fuzz'])
_PROFILE = os.environ.get('COHAB_HYPOTHESIS', 'ci')
if _PROFILE not in PROFILES:
    raise pytest.UsageError(f'COHAB_HYPOTHESIS={_PROFILE!r}: not one of {", ".join(PROFILES)}')
settings.load_profile(_PROFILE)


def pytest_configure(config: pytest.Config) -> None:
    """Declare the markers."""
    config.addinivalue_line('markers', 'ros: starts a DDS graph (nodes, workspace processes)')
    config.addinivalue_line('markers', 'slow: takes longer than about half a minute')


def pytest_sessionfinish(session: pytest.Session, exitstatus: int) -> None:
    """A marker selection that leaves a package without tests is not a failure."""
    if exitstatus == pytest.ExitCode.NO_TESTS_COLLECTED and session.config.option.markexpr:
        session.exitstatus = pytest.ExitCode.OK
