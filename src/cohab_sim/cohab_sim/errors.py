"""The simulation layer's exception, under cohab's one base (cohab_core.errors.CohabError).

cohab_core.errors holds one subclass per layer; until it names this layer's, it lives here.
"""

from __future__ import annotations

from cohab_core.errors import CohabError


class SimulationError(CohabError):
    """A world, action, fault or simulated human the simulator cannot accept."""
