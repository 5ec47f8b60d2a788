"""Shared fixtures (cohab_core.testing)."""

from cohab_core.testing import USAR, commander_problem, usar_domain, usar_scenario, write

__all__ = ['USAR', 'commander_problem', 'usar_domain', 'usar_scenario', 'write']
