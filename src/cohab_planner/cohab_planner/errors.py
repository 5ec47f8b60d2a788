"""The planner layer's one exception type."""

from __future__ import annotations


class PlanningError(Exception):
    """A planning problem the planner cannot accept (bad horizon, profiles, resources)."""
