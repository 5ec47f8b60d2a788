"""The robot's problem in an instance set's domain, and when a domain is the same model.

``eval run`` plans the robot in the domain of the instances (the world the human acts in).
The robot's problem (its scenario's ``robot.pddl``) names a domain in ``(:domain NAME)``:

- the instances' domain name: read as it is;
- another name, and the robot scenario's domain file is *structurally the same* as the
  instances' (``domain_differences`` is empty: the same types and parents, constants,
  predicates with their argument types, and action schemas with the same parameters,
  preconditions and effects, up to the names of variables, the order of conjuncts, comments
  and layout): the same model under another name, read in the instances' domain;
- the bundled paper robot (``usar_eval``, the default of a set without ``robot/``, e.g. the
  authors' own instances, whose archives hold no robot side): its problem (the robot in
  room1, triage in room1 ending without a medkit) is the paper's robot in any rendering of
  the paper's world, so it is read in the instances' domain, every type, predicate and
  object checked there; the note names how the two domains differ;
- anything else: an EvaluationError naming both domains and their first differences.

``robot_note`` says which case applies, once per run; ``robot_problem`` reads the problem.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from pathlib import Path

from cohab_core.errors import BeliefModelError, EvaluationError
from cohab_core.pddl import Domain, Problem, load_domain, load_problem
from cohab_core.sexpr import SExpr, SList
from cohab_core.textfile import read_text

MAX_DIFFERENCES = 4
"""Differences named in a message."""
_HEADER = re.compile(r'\(\s*:domain\s+([^()\s]+)\s*\)', re.I)


def _names(items: Iterator[str] | list[str]) -> str:
    return ', '.join(sorted(items))


def _canonical(node: SExpr, names: dict[str, str]) -> str:
    """A formula as text: variables by order of binding, conjuncts sorted."""
    if not isinstance(node, SList):
        text = str(node)
        return names.get(text, text) if text.startswith('?') else text
    if node and node[0] in ('exists', 'forall') and len(node) == 3 \
            and isinstance(node[1], SList):
        scope = dict(names)
        for item in node[1]:
            if str(item).startswith('?'):
                scope[str(item)] = f'?v{len(scope)}'
        bound = ' '.join(_canonical(i, scope) for i in node[1])
        return f'({node[0]} ({bound}) {_canonical(node[2], scope)})'
    parts = [_canonical(i, names) for i in node]
    if parts and parts[0] == 'and':
        parts = ['and', *sorted(parts[1:])]
    return '(' + ' '.join(parts) + ')'


def _action_forms(domain: Domain) -> dict[str, str]:
    """Each action schema of the domain as canonical text (parameters typed by position)."""
    out = {}
    for sec in domain.sexpr[2:]:
        if not isinstance(sec, SList) or not sec or sec[0] != ':action' or len(sec) < 2:
            continue
        name = str(sec[1])
        schema = domain.actions.get(name)
        if schema is None:
            continue
        names = {var: f'?p{i}' for i, (var, _) in enumerate(schema.parameters)}
        fields = {str(sec[i]): sec[i + 1] for i in range(2, len(sec) - 1, 2)}
        typed = ' '.join(f'{names[v]} - {t}' for v, t in schema.parameters)
        body = ' '.join(f'{key} {_canonical(fields[key], names)}'
                        for key in (':precondition', ':effect') if key in fields)
        out[name] = f'({typed}) {body}'
    return out


def domain_differences(ours: Domain, theirs: Domain) -> list[str]:
    """How two domains differ as models (empty: structurally the same, names aside)."""
    out = []
    a, b = ours.name, theirs.name
    for what, left, right in (('type', ours.types, theirs.types),
                              ('constant', ours.constants, theirs.constants),
                              ('predicate', ours.predicates, theirs.predicates),
                              ('action', _action_forms(ours), _action_forms(theirs))):
        only_left = set(left) - set(right)
        only_right = set(right) - set(left)
        if only_left:
            out.append(f'{what}s {_names(only_left)} only in {a}')
        if only_right:
            out.append(f'{what}s {_names(only_right)} only in {b}')
        for key in sorted(set(left) & set(right)):
            if left[key] != right[key]:
                out.append(f'{what} {key} differs' if what == 'action' else
                           f'{what} {key}: {left[key]} in {a}, {right[key]} in {b}')
    return out


def declared_domain(problem: Path) -> str:
    """The NAME of a problem file's ``(:domain NAME)`` (lower case; '' if none)."""
    try:
        match = _HEADER.search(read_text(problem))
    except OSError as err:
        raise EvaluationError(f'cannot read the robot problem: {err.strerror}',
                              str(problem)) from err
    return match.group(1).lower() if match else ''


def robot_note(problem: Path, robot_domain: Path, paper_robot: bool,
               domain: Domain) -> str | None:
    """None when ``problem`` is for ``domain``; else why it is read there (or an error)."""
    declared = declared_domain(problem)
    if not declared or declared == domain.name:
        return None
    try:
        own = load_domain(robot_domain)
    except BeliefModelError as err:
        raise EvaluationError(f'robot side: {err}') from err
    if own.name != declared:
        raise EvaluationError(f'the robot problem is for domain {declared}, but the robot '
                              f"scenario's domain is {own.name!r} ({robot_domain})",
                              str(problem))
    differences = domain_differences(own, domain)
    if not differences:
        return (f'robot side: {problem.name} is for domain {declared}, the instances\' '
                f'domain {domain.name} is the same model under another name (same types, '
                'predicates and action schemas): the robot is planned in it')
    shown = '; '.join(differences[:MAX_DIFFERENCES]) + \
        ('; ...' if len(differences) > MAX_DIFFERENCES else '')
    if paper_robot:
        return (f"robot side: the paper's robot ({problem.name}, domain {declared}) is read "
                f"in the instances' domain {domain.name}, which is another rendering of the "
                f'world ({shown})')
    raise EvaluationError(f'the robot problem is for domain {declared}, which is not the '
                          f"instances' domain {domain.name} ({domain.path}) and not the same "
                          f'model ({shown}): give --robot a scenario in the instances\' '
                          'domain', str(problem))


def robot_problem(problem: Path, robot_domain: Path, paper_robot: bool,
                  domain: Domain) -> Problem:
    """The robot's problem read in ``domain`` (``robot_note``'s rules; errors as its)."""
    text = None
    if robot_note(problem, robot_domain, paper_robot, domain) is not None:
        text = _HEADER.sub(f'(:domain {domain.name})', read_text(problem), count=1)
    try:
        return load_problem(problem, domain, text)
    except BeliefModelError as err:
        raise EvaluationError(f'robot side: {err}') from err
