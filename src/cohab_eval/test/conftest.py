"""Shared fixtures: instance sets written once per session (generation is the slow part)."""

from __future__ import annotations

from pathlib import Path

import pytest
from cohab_eval.instances import generate_set


@pytest.fixture(scope='session')
def small_set(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, list[Path]]:
    """The paper's grid with one problem per (|Ψ|, observations) cell: 30 instances."""
    out = tmp_path_factory.mktemp('small') / 'set'
    return out, generate_set(out, seed=0, per_cell=1)


@pytest.fixture(scope='session')
def full_set(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, list[Path]]:
    """The paper's 360 instances (about 15 s)."""
    out = tmp_path_factory.mktemp('full') / 'set'
    return out, generate_set(out, seed=0)
