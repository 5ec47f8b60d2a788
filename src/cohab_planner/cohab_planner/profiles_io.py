"""Resource profiles (section 2.3) as YAML, for ``plan --profiles FILE``.

::

    origin_step: 0
    profiles:
      - resource: mk1
        kind: usage                      # G^λ
        source_agent: commander
        priority: 1.0
        zero_conflict: false
        values: [0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 1, 0]
      - resource: mk1
        kind: fluent                     # G^{f^λ}
        fluent: (at mk1 room2)
        source_agent: commander
        values: [1, 1, 1, 1, 1, 1, 1, 0]

``values[i]`` is the value at step origin + i (see ``cohab_belief.profile``). Profiles of
one file may differ in length: shorter ones are padded with their last value.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml
from cohab_core.errors import BeliefModelError, PlanningError, ProfileError
from cohab_core.profile import ProfileKind, ProfileSet, ResourceProfile, make_set
from cohab_core.task import Fact
from cohab_core.textfile import parse_yaml, read_text

_KEYS = {'resource', 'kind', 'fluent', 'source_agent', 'priority', 'zero_conflict', 'values'}


def dumps(profiles: ProfileSet) -> str:
    """YAML text of a profile set."""
    out = []
    for p in profiles.profiles:
        entry: dict[str, Any] = {'resource': p.resource, 'kind': p.kind.name.lower()}
        if p.fluent is not None:
            entry['fluent'] = str(p.fluent)
        entry.update(source_agent=p.source_agent, priority=p.priority,
                     zero_conflict=p.zero_conflict, values=list(p.values))
        out.append(entry)
    return yaml.safe_dump({'origin_step': profiles.origin_step, 'profiles': out},
                          sort_keys=False, default_flow_style=None)


def write_profiles(path: str | Path, profiles: ProfileSet) -> None:
    """Write a profile set to a YAML file."""
    Path(path).write_text(dumps(profiles))


def loads(text: str, where: str = '<string>') -> ProfileSet:
    """Read a profile set; PlanningError naming ``where`` (and the entry) otherwise."""
    try:
        data = parse_yaml(text, where)
    except BeliefModelError as err:
        raise PlanningError(err.reason, err.path, err.line) from err
    if not isinstance(data, dict) or not isinstance(data.get('profiles'), list):
        raise PlanningError(f'{where}: expected a mapping with a list "profiles"')
    origin = data.get('origin_step', 0)
    if not isinstance(origin, int) or isinstance(origin, bool):
        raise PlanningError(f'{where}: origin_step must be an integer, got {origin!r}')
    entries = [_entry(raw, f'{where}: profiles[{i}]') for i, raw in enumerate(data['profiles'])]
    try:
        return make_set(origin, entries)
    except ProfileError as err:
        raise PlanningError(f'{where}: {err}') from err


def read_profiles(path: str | Path) -> ProfileSet:
    """Read a profile set from a YAML file."""
    try:
        text = read_text(path)
    except BeliefModelError as err:
        raise PlanningError(err.reason, err.path, err.line) from err
    except OSError as err:
        raise PlanningError(f'{path}: cannot read profiles: {err.strerror or err}') from err
    return loads(text, str(path))


def _entry(raw: object, where: str) -> ResourceProfile:
    if not isinstance(raw, dict):
        raise PlanningError(f'{where}: expected a mapping')
    unknown = set(raw) - _KEYS
    if unknown:
        raise PlanningError(f'{where}: unknown keys {sorted(unknown)}')
    kind_name = str(raw.get('kind', '')).upper()
    if kind_name not in ProfileKind.__members__:
        raise PlanningError(f'{where}: kind must be usage or fluent, got {raw.get("kind")!r}')
    values = raw.get('values')
    if not isinstance(values, list) or not all(
            isinstance(v, int | float) and not isinstance(v, bool) for v in values):
        raise PlanningError(f'{where}: values must be a list of numbers')
    zero = raw.get('zero_conflict', False)
    if not isinstance(zero, bool):
        raise PlanningError(f'{where}: zero_conflict must be true or false, got {zero!r}')
    priority = raw.get('priority', 1.0)
    if not isinstance(priority, int | float) or isinstance(priority, bool):
        raise PlanningError(f'{where}: priority must be a number in [0, 1], got {priority!r}')
    fluent = None
    if raw.get('fluent') is not None:
        try:
            fluent = Fact.parse(str(raw['fluent']))
        except BeliefModelError as err:
            raise PlanningError(f'{where}: {err}') from err
    try:
        return ResourceProfile(str(raw.get('resource', '')), ProfileKind[kind_name],
                               tuple(values), fluent, str(raw.get('source_agent', '')),
                               float(priority), zero)
    except (ProfileError, TypeError, ValueError) as err:
        raise PlanningError(f'{where}: {err}') from err
