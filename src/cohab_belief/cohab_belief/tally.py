"""The belief node's counts of the observations it received, their summary, its log lines."""

from __future__ import annotations

from collections.abc import Mapping

from cohab_core.human import Observation

from . import belief as progression
from .belief import HumanBelief, ObservationResult

REJECTED = ('malformed', 'stranger', progression.NOT_APPLICABLE, progression.CONFLICT,
            progression.LATE, progression.AHEAD, 'expired', 'dropped')
"""The counts of observations not applied, in the summary line's order."""

ERROR, WARNING, INFO = 'error', 'warning', 'info'
"""The severities of ``report``'s lines."""

COUNTED = ('received', 'other human', *progression.OUTCOMES, *REJECTED)
"""Every count the node keeps (all present from configure on: two threads update them)."""


def summary(counts: Mapping[str, int], belief: HumanBelief) -> str:
    """One line: received, accepted, pending, duplicates, other humans', not applied by why."""
    rejected = ', '.join(f'{counts[k]} {k}' for k in REJECTED)
    return (f'{counts["received"]} received, {len(belief.observations)} accepted in the belief '
            f'(step {belief.step}), {len(belief.pending)} pending, '
            f'{counts[progression.DUPLICATE]} duplicates, {counts["other human"]} of other '
            f'humans; not applied: {sum(counts[k] for k in REJECTED)} ({rejected})')


def report(obs: Observation, result: ObservationResult) -> list[tuple[str, str]]:
    """(severity, text) of each thing the belief did with ``obs`` (and to the others)."""
    label = f'step {result.step} {obs.label}'
    lines = []
    if result.outcome == progression.AHEAD:
        lines.append((ERROR, f'step {obs.step} of HumanAction {obs.label} rejected: '
                             f'{result.reason}'))
    elif result.outcome == progression.NOT_APPLICABLE:
        lines.append((WARNING, f'{obs.label} not applied: {result.reason}'))
    elif result.outcome == progression.PENDING:
        lines.append((WARNING, f'{label} not applied yet: {result.reason}'))
    elif result.outcome == progression.DUPLICATE:
        lines.append((INFO, f'{label}: {result.reason}, ignored'))
    elif not result.accepted:
        lines.append((WARNING, f'{label} rejected: {result.outcome}: {result.reason}'))
    lines += [(INFO, f'step {other.step} {other.label} applied: {label} came before it')
              for other in result.applied]
    lines += [(WARNING, f'step {other.step} {other.label} withdrawn, pending: not applicable '
                        f'after {label}') for other in result.withdrawn]
    lines += [(WARNING, f'step {r.observation.step} {r.observation.label} rejected: {r.reason}')
              for r in result.dropped]
    return lines
