"""Scenario files: the YAML that ties a world together (domains, problems, agents, Λ, Γ).

::

    name: usar
    domain: domain.pddl                  # default domain of every agent
    humans:
      - agent: commander
        problem: commander.pddl          # bel(commander, .) = :init, goal(commander, .) = :goal
        priority: 1.0                    # weight of this human's profiles, [0, 1]
        zero_conflict: false             # section 2.3: conflicts with him are forbidden
        hypotheses:                      # how Ψ is built (section 2.2.1)
          filter: ["(conducted_triage commander ?l)"]
          extra: ["(not (has_medkit commander))"]
          priors: uniform                # or {goal text: weight}
          # file: hyps.dat               # explicit Ψ instead (benchmark format)
    robot: {agent: robot, problem: robot.pddl}
    resources:
      objects: [mk1, mk2]                # Λ
      influences: ["(at {resource} ?l)"] # Γ(λ): the fluents λ influences
      in_use: ["(has ?agent {resource})"]  # the atoms that mean "λ is in use by ?agent"
    parameters: {beta: 1.0, horizon: 12, behaviour: compromise}
    layout: {room1: [0, 2], hall1: [0, 0]}  # optional: 2-D positions of locations (m)
    strict: false                        # optional: PDDL quirks are errors, not warnings

Paths are relative to the scenario file. Loading a scenario reads its PDDL files once to
collect their quirks (``Scenario.warnings``; see ``quirks``); in strict mode the first quirk
or error of those files is raised there. A scenario is named by a path (file or folder
holding ``scenario.yaml``) or by a bundled name such as ``usar`` (looked up in
``$COHAB_SCENARIO_PATH`` and in the share folders of packages registering the ament
resource ``cohab_scenarios``).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .errors import BeliefModelError
from .loader import read_files
from .quirks import PddlWarning, default_strict
from .task import Fact, Goal, Literal, matches, parse_pattern
from .textfile import check_path, read_yaml, shown

SCENARIO_FILE = 'scenario.yaml'
RESOURCE_TYPE = 'cohab_scenarios'


@dataclass(frozen=True)
class HypothesisSpec:
    """How to build Ψ: atom patterns and extra literals, or an explicit file; priors."""

    filter: tuple[Fact, ...] = ()
    extra: Goal = ()
    priors: str | dict[str, float] = 'uniform'
    file: Path | None = None


@dataclass(frozen=True)
class AgentSpec:
    """One agent's model files and its weight."""

    agent: str
    domain: Path
    problem: Path
    priority: float = 1.0
    zero_conflict: bool = False
    hypotheses: HypothesisSpec = field(default_factory=HypothesisSpec)


@dataclass(frozen=True)
class ResourceSpec:
    """Λ with Γ (influenced fluents) and the atoms that mean "in use"."""

    objects: tuple[str, ...] = ()
    influences: tuple[str, ...] = ()
    in_use: tuple[str, ...] = ()

    def fluent_patterns(self, resource: str) -> list[Fact]:
        """Γ(λ) as atom patterns."""
        return [parse_pattern(p.replace('{resource}', resource)) for p in self.influences]

    def usage_patterns(self, resource: str, agent: str) -> list[Fact]:
        """Atoms meaning ``agent`` uses ``resource``."""
        return [parse_pattern(p.replace('{resource}', resource).replace('?agent', agent))
                for p in self.in_use]

    def influenced(self, fact: Fact) -> str | None:
        """The resource whose Γ contains ``fact`` (the fluent is in ξ), else None."""
        for resource in self.objects:
            if any(matches(p, fact) for p in self.fluent_patterns(resource)):
                return resource
        return None

    def in_use_by(self, fact: Fact, agent: str) -> str | None:
        """The resource that ``fact`` says ``agent`` is using, else None."""
        for resource in self.objects:
            if any(matches(p, fact) for p in self.usage_patterns(resource, agent)):
                return resource
        return None


@dataclass(frozen=True)
class Scenario:
    """A loaded scenario file."""

    name: str
    path: Path
    humans: tuple[AgentSpec, ...]
    robot: AgentSpec | None
    resources: ResourceSpec
    parameters: dict[str, Any]
    layout: dict[str, tuple[float, float]] = field(default_factory=dict)
    """Positions (x, y) of locations for drawing the map, from the optional ``layout:`` block.

    Names are lower-cased; whether they are locations is checked by whoever draws the map
    (``cohab_viz.layout``), which places the locations missing here itself.
    """
    strict: bool = False
    """PDDL quirks of the scenario's files are errors (``strict: true`` or asked by the caller)."""
    warnings: tuple[PddlWarning, ...] = ()
    """The quirks of the scenario's PDDL files, accepted (``file:line: warning: ...``)."""

    @property
    def folder(self) -> Path:
        """Folder the scenario's relative paths start from."""
        return self.path.parent

    def human(self, agent: str) -> AgentSpec:
        """The spec of one human; BeliefModelError for an unknown name."""
        for spec in self.humans:
            if spec.agent == agent:
                return spec
        names = ', '.join(h.agent for h in self.humans)
        raise BeliefModelError(f'unknown human {agent!r} (scenario has: {names})',
                               str(self.path))


def bundled_scenarios() -> dict[str, Path]:
    """Bundled scenario names and their files."""
    found: dict[str, Path] = {}
    for root in _scenario_roots():
        if root.is_dir():
            for sub in sorted(root.iterdir()):
                if (sub / SCENARIO_FILE).is_file():
                    found.setdefault(sub.name, sub / SCENARIO_FILE)
    return found


def _scenario_roots() -> list[Path]:
    roots = [Path(p) for p in os.environ.get('COHAB_SCENARIO_PATH', '').split(os.pathsep) if p]
    try:
        from ament_index_python.packages import get_package_share_directory
        from ament_index_python.resources import get_resources
        for package in sorted(get_resources(RESOURCE_TYPE)):
            roots.append(Path(get_package_share_directory(package)) / 'scenarios')
    except (ImportError, OSError):  # plain Python, or no ament prefix path set
        pass
    return roots


def resolve(name_or_path: str | Path) -> Path:
    """The scenario file for a path or a bundled name; BeliefModelError if there is none."""
    path = check_path(name_or_path, 'scenario')
    try:
        if path.is_dir():
            path = path / SCENARIO_FILE
        if path.is_file():
            return path.resolve()
    except OSError as err:
        raise BeliefModelError(f'cannot read scenario: {err.strerror}', shown(path)) from err
    bundled = bundled_scenarios()
    if str(name_or_path) in bundled:
        return bundled[str(name_or_path)]
    known = ', '.join(sorted(bundled)) or 'none found'
    raise BeliefModelError(f'no scenario file or bundled scenario named {str(name_or_path)!r}'
                           f' (bundled: {known})')


def load_scenario(name_or_path: str | Path, strict: bool | None = None) -> Scenario:
    """Read and check a scenario file; errors name the file and the offending key.

    Strict mode applies if ``strict``, the file's ``strict: true`` or an enclosing
    ``quirks.reading`` block asks for it.
    """
    path = resolve(name_or_path)
    try:
        data = read_yaml(path)
    except OSError as err:
        raise BeliefModelError(f'cannot read scenario: {err.strerror}', str(path)) from err
    reader = _Reader(path)
    if not isinstance(data, dict):
        raise reader.error('', 'a scenario file must be a mapping')
    default_domain = data.get('domain')
    humans_raw = data.get('humans')
    if not isinstance(humans_raw, list) or not humans_raw:
        raise reader.error('humans', 'expected a non-empty list of human agents')
    humans = tuple(reader.agent(h, f'humans[{i}]', default_domain)
                   for i, h in enumerate(humans_raw))
    if len({h.agent for h in humans}) != len(humans):
        raise reader.error('humans', 'agent names must be unique')
    robot = reader.agent(data['robot'], 'robot', default_domain) if 'robot' in data else None
    res = data.get('resources', {}) or {}
    if not isinstance(res, dict):
        raise reader.error('resources', 'expected a mapping')
    resources = ResourceSpec(tuple(reader.strings(res, 'objects', 'resources')),
                             tuple(reader.strings(res, 'influences', 'resources')),
                             tuple(reader.strings(res, 'in_use', 'resources')))
    for key in ('influences', 'in_use'):
        for i, text in enumerate(getattr(resources, key)):
            reader.pattern(text.replace('{resource}', 'x'), f'resources.{key}[{i}]')
    params = data.get('parameters', {}) or {}
    if not isinstance(params, dict):
        raise reader.error('parameters', 'expected a mapping')
    strict_key = data.get('strict', False)
    if not isinstance(strict_key, bool):
        raise reader.error('strict', f'expected true or false, got {strict_key!r}')
    strict = bool(strict) or strict_key or default_strict()
    agents = humans if robot is None else (*humans, robot)
    return Scenario(str(data.get('name', path.parent.name)), path, humans, robot, resources,
                    dict(params), reader.layout(data.get('layout')), strict,
                    _pddl_warnings(agents, strict))


def _pddl_warnings(agents: tuple[AgentSpec, ...], strict: bool) -> tuple[PddlWarning, ...]:
    """The quirks of the agents' domains and problems; strict mode raises the first one.

    Outside strict mode an error is left to whoever loads the file for use.
    """
    found: dict[PddlWarning, None] = {}
    for spec in agents:
        try:
            files = read_files(spec.domain, spec.problem, strict)
            found.update(dict.fromkeys(files.domain.warnings))
            found.update(dict.fromkeys(files.problem.warnings))
        except BeliefModelError:
            if strict:
                raise
    return tuple(found)


class _Reader:
    """Field readers that report ``file: key: problem``."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def error(self, key: str, message: str) -> BeliefModelError:
        return BeliefModelError(f'{key}: {message}' if key else message, str(self.path))

    def file(self, value: object, key: str) -> Path:
        if not isinstance(value, str) or not value:
            raise self.error(key, 'expected a file name')
        try:
            path = check_path(self.path.parent / check_path(value)).resolve()
            found = check_path(path).is_file()
        except BeliefModelError as err:  # a name no file can have
            raise self.error(key, f'{err.reason}: {err.path}') from None
        except OSError as err:
            raise self.error(key, f'cannot read {shown(value)}: {err.strerror}') from err
        if not found:
            raise self.error(key, f'file not found: {path}')
        return path

    def strings(self, data: dict, name: str, where: str) -> list[str]:
        value = data.get(name, [])
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            raise self.error(f'{where}.{name}', 'expected a list of strings')
        return value

    def pattern(self, text: str, key: str) -> Fact:
        try:
            return parse_pattern(text)
        except BeliefModelError as err:
            raise self.error(key, str(err)) from err

    def layout(self, raw: object) -> dict[str, tuple[float, float]]:
        """``layout: {location: [x, y], ...}`` (absent or empty: {}); names lower-cased."""
        if raw is None:
            return {}
        if not isinstance(raw, dict):
            raise self.error('layout', 'expected a mapping location -> [x, y]')
        out: dict[str, tuple[float, float]] = {}
        for name, value in raw.items():
            if not isinstance(name, str) or not name.strip() or any(
                    c.isspace() or c in '()' for c in name.strip()):
                raise self.error('layout', f'{name!r} is not a location name')
            key = f'layout.{name}'
            if not (isinstance(value, list) and len(value) == 2 and all(
                    isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)
                    for v in value)):
                raise self.error(key, f'expected [x, y], two finite numbers, got {value!r}')
            location = name.strip().lower()
            if location in out:
                raise self.error(key, f'{location!r} is given twice (names are '
                                 'case-insensitive)')
            out[location] = (float(value[0]), float(value[1]))
        return out

    def agent(self, raw: object, key: str, default_domain: object) -> AgentSpec:
        if not isinstance(raw, dict):
            raise self.error(key, 'expected a mapping with agent, problem and domain')
        agent = raw.get('agent')
        if not isinstance(agent, str) or not agent:
            raise self.error(f'{key}.agent', 'expected an agent name')
        domain = self.file(raw.get('domain', default_domain), f'{key}.domain')
        problem = self.file(raw.get('problem'), f'{key}.problem')
        priority = raw.get('priority', 1.0)
        if not isinstance(priority, int | float) or not 0.0 <= priority <= 1.0:
            raise self.error(f'{key}.priority', f'expected a number in [0, 1], got {priority!r}')
        zero = raw.get('zero_conflict', False)
        if not isinstance(zero, bool):
            raise self.error(f'{key}.zero_conflict', 'expected true or false')
        hyp = raw.get('hypotheses', {}) or {}
        if not isinstance(hyp, dict):
            raise self.error(f'{key}.hypotheses', 'expected a mapping')
        filt = tuple(self.pattern(t, f'{key}.hypotheses.filter[{i}]')
                     for i, t in enumerate(self.strings(hyp, 'filter', f'{key}.hypotheses')))
        extra = []
        for i, text in enumerate(self.strings(hyp, 'extra', f'{key}.hypotheses')):
            try:
                extra.append(Literal.parse(text))
            except BeliefModelError as err:
                raise self.error(f'{key}.hypotheses.extra[{i}]', str(err)) from err
        priors = hyp.get('priors', 'uniform')
        if priors != 'uniform' and not (isinstance(priors, dict) and all(
                isinstance(v, int | float) and v >= 0 for v in priors.values())):
            raise self.error(f'{key}.hypotheses.priors',
                             "expected 'uniform' or a mapping goal -> weight >= 0")
        hfile = self.file(hyp['file'], f'{key}.hypotheses.file') if 'file' in hyp else None
        return AgentSpec(agent, domain, problem, float(priority), zero,
                         HypothesisSpec(filt, tuple(extra), priors, hfile))
