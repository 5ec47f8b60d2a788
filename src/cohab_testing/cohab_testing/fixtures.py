"""Pytest fixtures and paths shared by the packages' tests.

Import them into a conftest.py (``from cohab_testing.fixtures import USAR, write``). The
bundled scenarios come from the ament index (package cohab_scenarios), not from a source
path, as installed code finds them. Fixtures that load a scenario with cohab_core live in
the conftest of the package whose tests use them (this package imports no cohab code).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest
from ament_index_python.packages import get_package_share_directory

SCENARIOS = Path(get_package_share_directory('cohab_scenarios')) / 'scenarios'
"""The bundled scenarios' folder."""
USAR = SCENARIOS / 'usar'
"""The bundled section-3 scenario's folder (domain.pddl, commander.pddl, scenario.yaml...)."""


@pytest.fixture
def write(tmp_path: Path) -> Callable[[str, str], Path]:
    """``write(name, text)``: write a text file under tmp_path and return its path."""
    def _write(name: str, text: str) -> Path:
        path = tmp_path / name
        path.write_text(text)
        return path
    return _write
