"""Shared fixtures (cohab_core.testing)."""

from cohab_core.testing import USAR, usar_scenario, write

__all__ = ['USAR', 'usar_scenario', 'write']
