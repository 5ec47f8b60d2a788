"""PDDL domains and problems: read, check with file:line errors, ground with Fast Downward.

The chain follows Fast Downward's translator (parse, normalize, instantiate): our reader
(``sexpr``) keeps line numbers and our checks name the offending construct and where it
is; FD's ``parsing_functions``, ``normalize`` and ``instantiate.explore`` then ground the
task (reachability-pruned, static facts removed). Supported: typed STRIPS, ``:equality``,
``:negative-preconditions``, negative goal literals, ``:action-costs``, and what FD's
normalize compiles into STRIPS operators: disjunctive and existential preconditions,
universal effects. What it cannot is refused where it is written, with its file:line:
conditional effects (``:conditional-effects``, ``(when ...)``) and universal preconditions
(``:universal-preconditions``, ``(forall ...)`` in a precondition), which FD turns into
derived predicates, and the requirements that include them (``:quantified-preconditions``,
``:adl``). The quirks classic planners accept are read with a warning each, or refused in
strict mode (``quirks``): a type against its dash, an action defined twice identically, an
object or constant declared twice, a requirement used but not declared; FD is handed the
normalised tree (dashes split, copies dropped, requirements added). Numeric fluents are
action costs only: ``(:functions ...)`` declares numeric functions (``- number``), and the
one numeric effect is ``(increase (total-cost) N)``, N a non-negative integer. Lists
nest at most ``sexpr.MAX_DEPTH`` deep. What FD still refuses is reported in one line
naming the domain file.
"""

from __future__ import annotations

import contextlib
import io
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

from .errors import BeliefModelError
from .quirks import PddlWarning, Quirks, default_strict
from .sexpr import SExpr, SList, Token, line_of, parse, parse_file
from .task import Fact, Goal, GroundTask, Literal, Operator

SUPPORTED_REQUIREMENTS = frozenset({
    ':strips', ':typing', ':equality', ':negative-preconditions', ':action-costs',
    ':disjunctive-preconditions', ':existential-preconditions'})
_NO_STRIPS = 'cannot be grounded to STRIPS operators'
REFUSED_REQUIREMENTS = {
    ':conditional-effects': f'conditional effects {_NO_STRIPS}',
    ':universal-preconditions': f'universal preconditions {_NO_STRIPS}',
    ':quantified-preconditions': f'it includes :universal-preconditions, which {_NO_STRIPS}; '
                                 'declare :existential-preconditions instead',
    ':adl': f'it includes :conditional-effects and :universal-preconditions, which '
            f'{_NO_STRIPS}; declare the parts used instead (:strips :typing :equality '
            ':negative-preconditions :disjunctive-preconditions :existential-preconditions)',
}
"""Requirements PDDL defines that the grounder cannot honour, and why."""
_CONNECTIVES = frozenset({'and', 'or', 'not', 'imply', 'exists', 'forall', 'when'})
_NUMERIC_EFFECTS = frozenset({'increase', 'decrease', 'assign', 'scale-up', 'scale-down'})
_COST_EFFECT = '(increase (total-cost) N) with N a non-negative integer'
_FD_MESSAGE = 300
"""Longest text of a Fast Downward error kept in our one-line message."""


@dataclass(frozen=True)
class ActionSchema:
    """A lifted action: name, typed parameters, and the line it is declared on."""

    name: str
    parameters: tuple[tuple[str, str], ...]
    line: int


@dataclass(frozen=True)
class Domain:
    """A checked PDDL domain D = <T, V, S, A> (types, constants, predicates, actions).

    ``requirements`` holds the declared ones and those assumed; ``sexpr`` is the
    normalised tree FD grounds; ``strict`` is inherited by the problems read against it.
    ``actions`` holds the first definition of each name; ``variants`` every definition of
    a name defined several times with different bodies (the variants of one observable
    action), and ``fd_names`` the name each variant after the first has in ``sexpr``
    (-> its action name and variant number).
    """

    name: str
    path: str
    requirements: frozenset[str]
    types: dict[str, str]
    constants: dict[str, str]
    predicates: dict[str, tuple[str, ...]]
    actions: dict[str, ActionSchema]
    sexpr: SList
    warnings: tuple[PddlWarning, ...] = ()
    strict: bool = False
    variants: dict[str, tuple[ActionSchema, ...]] = field(default_factory=dict)
    fd_names: dict[str, tuple[str, int]] = field(default_factory=dict)

    def is_subtype(self, sub: str, sup: str) -> bool:
        """Whether type ``sub`` is ``sup`` or below it."""
        return _is_subtype(self.types, sub, sup)


def _is_subtype(types: dict[str, str], sub: str, sup: str) -> bool:
    seen = set()
    while sub not in seen:
        if sub == sup:
            return True
        seen.add(sub)
        sub = types.get(sub, 'object')
    return sup == 'object'


@dataclass(frozen=True)
class Problem:
    """A checked problem instance <O, I, G> over a domain."""

    name: str
    path: str
    domain: Domain
    objects: dict[str, str]
    init: tuple[Fact, ...]
    goal: Goal
    metric: bool
    lines: dict[Fact, int]
    warnings: tuple[PddlWarning, ...] = ()
    strict: bool = False

    def object_type(self, name: str) -> str | None:
        """Type of an object or domain constant, None if unknown."""
        return self.objects.get(name, self.domain.constants.get(name))


# -- reading helpers --------------------------------------------------------------------
def _err(message: str, path: str, node: object) -> BeliefModelError:
    return BeliefModelError(message, path, line_of(node))


def _typed_list(items: Sequence[SExpr], path: str, what: str) -> list[tuple[Token, str]]:
    """``a b - t c`` -> [(a, t), (b, t), (c, object)]."""
    out: list[tuple[Token, str]] = []
    pending: list[Token] = []
    i = 0
    while i < len(items):
        item = items[i]
        if isinstance(item, SList):
            raise _err(f'unexpected list in {what}', path, item)
        if item == '-':
            if i + 1 >= len(items) or isinstance(items[i + 1], SList):
                raise _err(f"'-' without a type name in {what}", path, item)
            if not pending:
                raise _err(f"'-' with nothing before it in {what}", path, item)
            out.extend((name, str(items[i + 1])) for name in pending)
            pending = []
            i += 2
            continue
        pending.append(item)
        i += 1
    out.extend((name, 'object') for name in pending)
    return out


def _sections(root: SList, path: str, kind: str) -> tuple[str, dict[str, SList]]:
    if len(root) < 2 or root[0] != 'define' or not isinstance(root[1], SList) \
            or len(root[1]) != 2 or root[1][0] != kind:
        raise _err(f'expected (define ({kind} NAME) ...)', path, root)
    sections: dict[str, SList] = {}
    for sec in root[2:]:
        if not isinstance(sec, SList) or not sec or not isinstance(sec[0], Token):
            raise _err(f'expected a (:keyword ...) section in the {kind}', path, sec)
        key = str(sec[0])
        if key in sections and key != ':action':
            raise _err(f'duplicate section {key}', path, sec)
        sections.setdefault(key, sec)
    return str(root[1][1]), sections


# -- domain -----------------------------------------------------------------------------
def load_domain(path: str | Path, strict: bool | None = None) -> Domain:
    """Read and check a domain file; every problem found raises BeliefModelError.

    Quirks are warnings on the result, or errors if ``strict`` (default: the enclosing
    ``quirks.reading`` block's, else False).
    """
    path = str(path)
    quirks = Quirks(path, default_strict() if strict is None else strict)
    root = parse_file(path)
    name, sections = _sections(root, path, 'domain')
    allowed = {':requirements', ':types', ':constants', ':predicates', ':functions', ':action'}
    for key, sec in sections.items():
        if key not in allowed:
            raise _err(f'unsupported domain section {key}', path, sec)
    reqs = frozenset(str(r) for r in sections.get(':requirements', SList())[1:])
    for req in sections.get(':requirements', SList())[1:]:
        if isinstance(req, SList):
            raise _err('expected a requirement such as :strips, found a list', path, req)
        if str(req) in REFUSED_REQUIREMENTS:
            raise _err(f'unsupported requirement {req!s}: {REFUSED_REQUIREMENTS[str(req)]}',
                       path, req)
        if req not in SUPPORTED_REQUIREMENTS:
            raise _err(f'unsupported requirement {req!s}', path, req)
    quirks.split_domain_dashes(root)
    types = _type_hierarchy(_typed_list(sections.get(':types', SList())[1:], path, ':types'),
                            path, sections.get(':types'))
    if types:
        quirks.require(reqs, ':typing', sections[':types'], '(:types ...)')
    known_types = set(types) | {'object'}
    constants: dict[str, str] = {}
    declared = _typed_list(sections.get(':constants', SList())[1:], path, ':constants')
    lines: dict[str, int] = {}
    for cname, ctype in declared:
        if ctype not in known_types:
            raise _err(f'unknown type {ctype!r} of constant {cname!s}', path, cname)
        _declare(constants, lines, cname, ctype, types, 'constant', quirks)
    if len(declared) != len(constants):  # FD refuses the repeated names
        sec = sections[':constants']
        sec[1:] = [Token(word, sec.line) for cname, ctype in constants.items()
                   for word in (cname, '-', ctype)]
    predicates: dict[str, tuple[str, ...]] = {}
    _check_functions(sections.get(':functions', SList())[1:], path, known_types)
    for decl in sections.get(':predicates', SList())[1:]:
        if not isinstance(decl, SList) or not decl or isinstance(decl[0], SList):
            raise _err('malformed predicate declaration', path, decl)
        params = _typed_list(decl[1:], path, f'predicate {decl[0]!s}')
        for var, vtype in params:
            if vtype not in known_types:
                raise _err(f'unknown type {vtype!r} in predicate {decl[0]!s}', path, var)
        predicates[str(decl[0])] = tuple(t for _, t in params)
    domain = Domain(name, path, reqs, types, constants, predicates, {}, root)
    bodies: dict[str, list[SList]] = {}  # the distinct definitions of each action name
    copies: list[SList] = []
    for sec in root[2:]:
        if isinstance(sec, SList) and sec and sec[0] == ':action':
            known = bodies.get(str(sec[1]), []) if len(sec) > 1 else []
            original = next((d for d in known if d == sec), None)
            if original is not None:
                quirks.accept(sec, f'action {str(sec[1])!r} defined again, identical to '
                              f'its definition at line {original.line}', 'the copy is ignored')
                copies.append(sec)
                continue
            schema = _check_action(domain, sec, known_types, quirks)
            if known:
                _check_variant(domain, schema)
            else:
                domain.actions[schema.name] = schema
            bodies.setdefault(schema.name, []).append(sec)
            domain.variants.setdefault(schema.name, []).append(schema)
    renamed = _variant_names(domain, bodies, quirks)
    tree = _normalised(root, sections, copies, quirks.assumed, renamed)
    variants = {n: tuple(v) for n, v in domain.variants.items() if len(v) > 1}
    fd_names = {str(copy[1]): (str(orig[1]), k) for orig, (copy, k) in renamed.values()}
    return replace(domain, requirements=reqs | quirks.assumed, sexpr=tree,
                   warnings=quirks.done(), strict=quirks.strict, variants=variants,
                   fd_names=fd_names)


def _check_variant(domain: Domain, schema: ActionSchema) -> None:
    """A variant takes as many parameters as the first definition of its name."""
    first = domain.actions[schema.name]
    if len(schema.parameters) != len(first.parameters):
        raise BeliefModelError(f'action {schema.name!r} defined again with '
                               f'{len(schema.parameters)} parameter(s), but '
                               f'{len(first.parameters)} at line {first.line}: variants of '
                               'one action take the same '
                               'number of parameters', domain.path, schema.line)


def _variant_names(domain: Domain, bodies: dict[str, list[SList]],
                   quirks: Quirks) -> dict[int, tuple[SList, tuple[SList, int]]]:
    """One warning per repeated name; each variant after the first renamed for FD.

    Returns, by ``id`` of the definition, (the definition, (its renamed copy, variant)).
    """
    taken = set(bodies)
    out: dict[int, tuple[SList, tuple[SList, int]]] = {}
    for name, secs in bodies.items():
        if len(secs) < 2:
            continue
        lines = ', '.join(str(s.line) for s in secs)
        quirks.accept(secs[1], f'action {name!r} defined {len(secs)} times with different '
                      f'bodies (lines {lines})', f'read as {len(secs)} variants of one '
                      f'observable action: an observed ({name} ...) is any of them')
        for k, sec in enumerate(secs[1:], start=1):
            fd_name = f'{name}@{k}'
            while fd_name in taken:
                fd_name += '@'
            taken.add(fd_name)
            copy = SList(sec)
            copy.line = sec.line
            copy[1] = Token(fd_name, line_of(sec[1], sec.line) or sec.line)
            out[id(sec)] = (sec, (copy, k))
    return out


def _type_hierarchy(declared: Sequence[tuple[Token, str]], path: str,
                    section: SExpr | None) -> dict[str, str]:
    """Type -> parent type of ``(:types ...)``: a tree under ``object``, else an error.

    Refused, at the declaration's line: a parent that is not declared, a type declared again
    with another parent, a parent for ``object``, and a cycle (``a - b``, ``b - a``), which
    would leave the hierarchy without a root.
    """
    types: dict[str, str] = {}
    where: dict[str, Token] = {}
    for tname, parent in declared:
        name = str(tname)
        if name == 'object' and parent != 'object':
            raise _err(f"type 'object' is the root of every type; it has no parent "
                       f'({parent!r} given)', path, tname)
        if name in types and types[name] != parent:
            raise _err(f'type {name!r} declared again with parent {parent!r} (parent '
                       f'{types[name]!r} at line {line_of(where[name])})', path, tname)
        types[name] = parent
        where.setdefault(name, tname)
    for name, parent in types.items():
        if parent != 'object' and parent not in types:
            raise _err(f'unknown parent type {parent!r} of type {name!r}', path,
                       where.get(name, section))
    for name in types:
        chain = [name]
        while (parent := types.get(chain[-1], 'object')) != 'object':
            if parent in chain:
                cycle = ' - '.join(chain[chain.index(parent):] + [parent])
                raise _err(f'type cycle {cycle}: every type must lead up to object', path,
                           where[chain[-1]])
            chain.append(parent)
    return types


def _check_functions(items: Sequence[SExpr], path: str, known_types: set[str]) -> None:
    """``(:functions (name ?p - type ...) - number ...)``: numeric functions only."""
    i = 0
    while i < len(items):
        decl = items[i]
        if not isinstance(decl, SList) or not decl or isinstance(decl[0], SList) \
                or decl[0] == '-' or decl[0].startswith('?'):
            raise _err('malformed function declaration: expected (name ?param - type ...)',
                       path, decl)
        for var, vtype in _typed_list(decl[1:], path, f'function {decl[0]!s}'):
            if not var.startswith('?'):
                raise _err(f'function {decl[0]!s}: parameter {var!s} must start with ?', path,
                           var)
            if vtype not in known_types:
                raise _err(f'unknown type {vtype!r} in function {decl[0]!s}', path, var)
        i += 1
        if i < len(items) and items[i] == '-':
            ftype = items[i + 1] if i + 1 < len(items) else None
            if ftype is None or isinstance(ftype, SList):
                raise _err(f"'-' without a type name after function {decl[0]!s}", path,
                           items[i])
            if ftype != 'number':
                raise _err(f'function {decl[0]!s} has type {ftype!s}: only numeric functions '
                           '(- number) are supported, not object fluents', path, ftype)
            i += 2


def _declare(table: dict[str, str], lines: dict[str, int], name: Token, new: str,
             types: dict[str, str], kind: str, quirks: Quirks) -> None:
    """Enter ``name - new``; a name declared again is a quirk if one type covers the other."""
    key = str(name)
    old = table.get(key)
    if old is None:
        table[key] = new
        lines[key] = line_of(name, 0) or 0
        return
    first = lines[key]
    if old == new:
        quirks.accept(name, f'{kind} {key} declared twice (first at line {first})', 'kept once')
    elif _is_subtype(types, new, old) or _is_subtype(types, old, new):
        narrow, broad = (new, old) if _is_subtype(types, new, old) else (old, new)
        quirks.accept(name, f'{kind} {key} declared as {new!r} here and as {old!r} at line '
                      f'{first}', f'read as {narrow!r}, a kind of {broad!r}')
        table[key] = narrow
    else:
        raise _err(f'{kind} {key} declared twice with different types ({old!r} at line '
                   f'{first}, {new!r} here)', quirks.path, name)


def _normalised(root: SList, sections: dict[str, SList], copies: list[SList],
                assumed: set[str],
                renamed: dict[int, tuple[SList, tuple[SList, int]]]) -> SList:
    """The tree FD grounds: no copies of actions, variants renamed, requirements assumed."""
    tree = SList(renamed[id(sec)][1][0] if id(sec) in renamed else sec
                 for sec in root if all(sec is not c for c in copies))
    tree.line = root.line
    if assumed:
        reqs = sections.get(':requirements')
        if reqs is None:
            reqs = SList([Token(':requirements', root.line)])
            reqs.line = root.line
            tree.insert(2, reqs)
        reqs.extend(Token(r, reqs.line) for r in sorted(assumed))
    return tree


def _check_action(domain: Domain, sec: SList, known_types: set[str],
                  quirks: Quirks) -> ActionSchema:
    path = domain.path
    if len(sec) < 2 or isinstance(sec[1], SList):
        raise _err('action without a name', path, sec)
    name = str(sec[1])
    fields: dict[str, SExpr] = {}
    rest = sec[2:]
    if len(rest) % 2:
        raise _err(f'action {name!r}: keyword without a value', path, sec)
    for key, value in zip(rest[::2], rest[1::2], strict=True):
        if key not in (':parameters', ':precondition', ':effect'):
            raise _err(f'action {name!r}: unknown keyword {key!s}', path, key)
        fields[str(key)] = value
    params_node = fields.get(':parameters', SList())
    if not isinstance(params_node, SList):
        raise _err(f'action {name!r}: :parameters must be a list', path, params_node)
    params = _typed_list(params_node, path, f'parameters of {name!r}')
    scope: dict[str, str] = {}
    for var, vtype in params:
        if not var.startswith('?'):
            raise _err(f'action {name!r}: parameter {var!s} must start with ?', path, var)
        if vtype not in known_types:
            raise _err(f'action {name!r}: unknown type {vtype!r}', path, var)
        scope[str(var)] = vtype
    if ':precondition' in fields:
        _check_formula(domain, fields[':precondition'], scope, f'precondition of {name!r}',
                       quirks)
    if ':effect' in fields:
        _check_formula(domain, fields[':effect'], scope, f'effect of {name!r}', quirks,
                       effect=True)
    return ActionSchema(name, tuple((str(v), t) for v, t in params), line_of(sec, 0) or 0)


def _check_formula(domain: Domain, node: SExpr, scope: dict[str, str], where: str,
                   quirks: Quirks, effect: bool = False) -> None:
    path = domain.path
    if not isinstance(node, SList):
        raise _err(f'{where}: expected a list, found {node!s}', path, node)
    if not node:
        return  # () is the empty condition
    head = node[0]
    if isinstance(head, SList):
        raise _err(f'{where}: expected a predicate or connective', path, node)
    if head == 'forall' and not effect:
        raise _err(f'{where}: universal preconditions (forall ...) are not supported: they '
                   f'{_NO_STRIPS}', path, node)
    if head in ('exists', 'forall'):
        if len(node) != 3 or not isinstance(node[1], SList):
            raise _err(f'{where}: malformed ({head!s} (vars) body)', path, node)
        if not effect:
            quirks.require(domain.requirements, ':existential-preconditions', node,
                           f'{where}: (exists ...)')
        inner = dict(scope)
        inner.update({str(v): t for v, t in _typed_list(node[1], path, where)})
        _check_formula(domain, node[2], inner, where, quirks, effect)
        return
    if head == 'when':
        raise _err(f'{where}: conditional effects (when ...) are not supported: the ground '
                   f'task has STRIPS operators only', path, node)
    if head in _CONNECTIVES:
        if head == 'not' and len(node) != 2:
            raise _err(f'{where}: (not ...) takes exactly one formula', path, node)
        if head == 'not' and not effect and not _is_equality(node[1]):
            quirks.require(domain.requirements, ':negative-preconditions', node,
                           f'{where}: (not ...)')
        if head in ('or', 'imply') and not effect:
            quirks.require(domain.requirements, ':disjunctive-preconditions', node,
                           f'{where}: ({head!s} ...)')
        for sub in node[1:]:
            _check_formula(domain, sub, scope, where, quirks, effect)
        return
    if head in _NUMERIC_EFFECTS:
        if not effect:
            raise _err(f'{where}: ({head!s} ...) is an effect, not a condition', path, node)
        if head != 'increase' or len(node) != 3 or node[1] != ['total-cost'] \
                or isinstance(node[2], SList) or not node[2].isdigit():
            raise _err(f'{where}: the only numeric effect supported is {_COST_EFFECT}', path,
                       node)
        quirks.require(domain.requirements, ':action-costs', node, f'{where}: ({head!s} ...)')
        return
    if head == '=':
        if _is_equality(node):
            quirks.require(domain.requirements, ':equality', node, f'{where}: (= ...)')
        _check_terms(domain, node, node[1:], scope, where)
        return
    if head not in domain.predicates:
        raise _err(f'{where}: unknown predicate {head!s}', path, node)
    arity = len(domain.predicates[str(head)])
    if len(node) - 1 != arity:
        raise _err(f'{where}: predicate {head!s} takes {arity} argument(s), '
                   f'given {len(node) - 1}', path, node)
    _check_terms(domain, node, node[1:], scope, where)


def _is_equality(node: SExpr) -> bool:
    """``(= a b)`` between terms (not a numeric comparison)."""
    return isinstance(node, SList) and len(node) == 3 and node[0] == '=' \
        and not isinstance(node[1], SList)


def _check_terms(domain: Domain, node: SList, terms: Sequence[SExpr], scope: dict[str, str],
                 where: str) -> None:
    for term in terms:
        if isinstance(term, SList):
            raise _err(f'{where}: nested term in {node[0]!s}', domain.path, term)
        if term.startswith('?'):
            if term not in scope:
                raise _err(f'{where}: undeclared variable {term!s}', domain.path, term)
        elif term not in domain.constants:
            raise _err(f'{where}: unknown constant {term!s}', domain.path, term)


# -- problem ----------------------------------------------------------------------------
def load_problem(path: str | Path, domain: Domain, text: str | None = None,
                 strict: bool | None = None) -> Problem:
    """Read and check a problem against its domain (objects, types, arities, goal form).

    With ``text`` the problem is read from that string; ``path`` then only names it in
    error messages (e.g. a benchmark template after placeholder substitution). Quirks are
    warnings on the result, or errors if ``strict`` (default: strict if the domain was
    read strictly or an enclosing ``quirks.reading`` block is).
    """
    path = str(path)
    quirks = Quirks(path, (domain.strict or default_strict()) if strict is None else strict)
    root = parse_file(path) if text is None else parse(text, path)
    name, sections = _sections(root, path, 'problem')
    allowed = {':domain', ':objects', ':init', ':goal', ':metric', ':requirements'}
    for key, sec in sections.items():
        if key not in allowed:
            raise _err(f'unsupported problem section {key}', path, sec)
    dom = sections.get(':domain')
    if dom is None or len(dom) != 2:
        raise _err('missing (:domain NAME)', path, root)
    if dom[1] != domain.name:
        raise _err(f'problem is for domain {dom[1]!s}, but the domain is {domain.name!r}',
                   path, dom)
    known_types = set(domain.types) | {'object'}
    objects: dict[str, str] = {}
    lines_of: dict[str, int] = {}
    declared = sections.get(':objects', SList())
    quirks.split_dashes(declared, 1)
    for oname, otype in _typed_list(declared[1:], path, ':objects'):
        if otype not in known_types:
            raise _err(f'unknown type {otype!r} of object {oname!s}', path, oname)
        ctype = domain.constants.get(str(oname))
        if ctype is None:
            _declare(objects, lines_of, oname, otype, domain.types, 'object', quirks)
        elif domain.is_subtype(ctype, otype):
            quirks.accept(oname, f'object {oname!s} is also a constant of the domain',
                          f'read as the constant, of type {ctype!r}')
        else:
            raise _err(f'object {oname!s} of type {otype!r} is also a constant of the domain, '
                       f'of type {ctype!r}', path, oname)
    problem = Problem(name, path, domain, objects, (), (), ':metric' in sections, {})
    init: list[Fact] = []
    lines: dict[Fact, int] = {}
    for item in sections.get(':init', SList())[1:]:
        if isinstance(item, SList) and item and item[0] == '=':
            continue  # numeric fluent initialisation, e.g. (= (total-cost) 0)
        fact = _ground_atom(problem, item, 'init')
        init.append(fact)
        lines[fact] = line_of(item, 0) or 0
    goal_sec = sections.get(':goal')
    if goal_sec is None or len(goal_sec) != 2:
        raise _err('missing or malformed (:goal ...)', path, goal_sec or root)
    goal = tuple(_goal_literals(problem, goal_sec[1]))
    return Problem(name, path, domain, objects, tuple(dict.fromkeys(init)), goal,
                   problem.metric, lines, quirks.done(), quirks.strict)


def _ground_atom(problem: Problem, node: SExpr, where: str) -> Fact:
    path, domain = problem.path, problem.domain
    if not isinstance(node, SList) or not node or isinstance(node[0], SList):
        raise _err(f'{where}: expected a ground atom (predicate arg ...)', path, node)
    pred = str(node[0])
    if pred in _CONNECTIVES:
        raise _err(f'{where}: expected a ground atom, found ({pred} ...)', path, node)
    if pred not in domain.predicates:
        raise _err(f'{where}: unknown predicate {pred!r}', path, node)
    ptypes = domain.predicates[pred]
    if len(node) - 1 != len(ptypes):
        raise _err(f'{where}: predicate {pred!r} takes {len(ptypes)} argument(s), '
                   f'given {len(node) - 1}', path, node)
    args = []
    for arg, ptype in zip(node[1:], ptypes, strict=True):
        if isinstance(arg, SList) or arg.startswith('?'):
            raise _err(f'{where}: argument {arg!s} of {pred!r} must be an object', path, arg)
        otype = problem.object_type(str(arg))
        if otype is None:
            raise _err(f'{where}: unknown object {arg!s} in ({pred} ...)', path, arg)
        if not domain.is_subtype(otype, ptype):
            raise _err(f'{where}: object {arg!s} of type {otype!r} does not fit '
                       f'parameter type {ptype!r} of {pred!r}', path, arg)
        args.append(str(arg))
    return Fact(pred, tuple(args))


def _goal_literals(problem: Problem, node: SExpr) -> Iterator[Literal]:
    if isinstance(node, SList) and node and node[0] == 'and':
        for sub in node[1:]:
            yield from _goal_literals(problem, sub)
    elif isinstance(node, SList) and node and node[0] == 'not':
        if len(node) != 2:
            raise _err('goal: (not ...) takes exactly one atom', problem.path, node)
        yield Literal(_ground_atom(problem, node[1], 'goal'), False)
    else:
        yield Literal(_ground_atom(problem, node, 'goal'), True)


def check_literals(problem: Problem, literals: Iterable[Literal], where: str) -> None:
    """Check literals from elsewhere (a hypotheses file) against a problem's vocabulary."""
    for lit in literals:
        node = SList([Token(lit.fact.predicate, 0), *(Token(a, 0) for a in lit.fact.args)])
        _ground_atom(_no_path(problem, where), node, 'goal')


def _no_path(problem: Problem, where: str) -> Problem:
    return Problem(problem.name, where, problem.domain, problem.objects, problem.init,
                   problem.goal, problem.metric, problem.lines)


# -- grounding --------------------------------------------------------------------------
def _problem_sexpr(domain: Domain, name: str, objects: dict[str, str],
                   init: Iterable[Fact], goal: Goal, metric: bool) -> list:
    objs: list[str] = []
    for obj, otype in objects.items():
        objs += [obj, '-', otype]
    atoms = [[f.predicate, *f.args] for f in init]
    if metric:
        atoms.append(['=', ['total-cost'], '0'])
    goal_parts = [[lit.fact.predicate, *lit.fact.args] if lit.positive
                  else ['not', [lit.fact.predicate, *lit.fact.args]] for lit in goal]
    out = ['define', ['problem', name], [':domain', domain.name], [':objects', *objs],
           [':init', *atoms], [':goal', ['and', *goal_parts]]]
    if metric:
        out.append([':metric', 'minimize', ['total-cost']])
    return out


def ground(domain: Domain, objects: dict[str, str], init: Iterable[Fact], goal: Goal,
           name: str = 'task', metric: bool = True) -> GroundTask:
    """Ground <O, I, G> over a domain with FD's translator (reachability-pruned).

    Without an action-cost metric every action costs 1.
    """
    from fast_downward.translate import instantiate, normalize, options, pddl
    from fast_downward.translate.pddl_parser import parsing_functions

    init = tuple(dict.fromkeys(init))
    metric = metric and ':action-costs' in domain.requirements
    problem = _problem_sexpr(domain, name, objects, init, goal, metric)
    sink = io.StringIO()
    try:
        with contextlib.redirect_stdout(sink), contextlib.redirect_stderr(sink):
            options.set_options([domain.path, '<problem>'])
            fd_task = parsing_functions.parse_task(domain.sexpr, problem)
            if not goal:  # FD reads (and) as Truth, which normalize turns into an axiom
                fd_task.goal = pddl.Conjunction([])
            normalize.normalize(fd_task)
            _, atoms, actions, _, axioms, _ = instantiate.explore(fd_task)
    except (SystemExit, AssertionError, ValueError, KeyError, TypeError) as err:
        raise BeliefModelError(f'Fast Downward could not ground task {name!r}: '
                               f'{_one_line(err)}', domain.path) from err
    except Exception as err:  # FD's ParseError and friends carry no position
        raise BeliefModelError(f'Fast Downward rejected task {name!r}: {_one_line(err)}',
                               domain.path) from err
    if axioms:
        raise BeliefModelError('derived predicates (axioms) are not supported', domain.path)
    fluent = sorted({Fact(a.predicate, tuple(a.args)) for a in atoms}
                    | {f for f in init if f.predicate in _effect_predicates(fd_task)})
    index = {f: i for i, f in enumerate(fluent)}
    operators = []
    for act in sorted(actions, key=lambda a: a.name):
        words = act.name.strip('()').split()
        pre, neg = [], []
        for lit in act.precondition:
            fact = Fact(lit.predicate, tuple(lit.args))
            if fact not in index:
                if lit.negated:
                    continue
                break  # needs an unreachable atom
            (neg if lit.negated else pre).append(index[fact])
        else:
            for cond, _ in act.add_effects + act.del_effects:
                if cond:
                    raise BeliefModelError(f'conditional effects are not supported '
                                           f'(action {act.name})', domain.path)
            add = [index[Fact(e.predicate, tuple(e.args))] for _, e in act.add_effects]
            dele = [index[Fact(e.predicate, tuple(e.args))] for _, e in act.del_effects
                    if Fact(e.predicate, tuple(e.args)) in index]
            cost = act.cost if metric else 1
            schema, variant = domain.fd_names.get(words[0], (words[0], 0))
            operators.append(Operator.make(schema, words[1:], cost, pre, neg, add, dele,
                                           variant))
    static = frozenset(f for f in init if f not in index)
    init_state = 0
    for f in init:
        if f in index:
            init_state |= 1 << index[f]
    return GroundTask(tuple(fluent), tuple(operators), init_state, tuple(goal),
                      dict(objects), static, name)


def _one_line(err: BaseException) -> str:
    """FD's error text in one line: its message without the ``->Parsing ...`` trail.

    FD's ParseError reads ``Parsing domain``, one ``->Parsing ...`` line per level, the
    message, then ``Syntax: ...`` and ``Got: ...``.
    """
    lines = [ln.strip() for ln in str(err).splitlines() if ln.strip()]
    if any(ln.startswith('->') for ln in lines):
        lines = [ln for ln in lines[1:] if not ln.startswith('->')]
    text = '; '.join(lines) or type(err).__name__
    return text if len(text) <= _FD_MESSAGE else text[:_FD_MESSAGE - 3] + '...'


def _effect_predicates(fd_task: object) -> set[str]:
    return {eff.literal.predicate for act in fd_task.actions for eff in act.effects}


def ground_problem(problem: Problem) -> GroundTask:
    """Ground a problem exactly as written (all declared objects)."""
    return ground(problem.domain, problem.objects, problem.init, problem.goal,
                  problem.name, problem.metric)


def load_task(domain_path: str | Path, problem_path: str | Path,
              strict: bool | None = None) -> GroundTask:
    """Convenience: read, check and ground a domain/problem pair."""
    domain = load_domain(domain_path, strict)
    return ground_problem(load_problem(problem_path, domain))
