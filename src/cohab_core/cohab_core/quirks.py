"""PDDL quirks that classic planners accept: read with one warning each, or refused when strict.

The quirks accepted are the unambiguous ones: a type written against its dash
(``?x -block``), an action defined twice identically, an object or constant declared
twice, and a requirement used but not declared. Each yields one ``PddlWarning``
(``file:line: warning: what; what was assumed``); in strict mode each is a
``BeliefModelError`` instead. Core code never prints: the warnings of a file are kept on
what was read (``Domain.warnings``, ``Problem.warnings``, ``Scenario.warnings``) and handed
to the ``report`` callback of every enclosing ``reading`` block, which also sets the
strictness of the PDDL read inside it without an explicit ``strict``.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, MutableSequence
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass, field

from .errors import BeliefModelError
from .sexpr import SList, Token, line_of


@dataclass(frozen=True, slots=True)
class PddlWarning:
    """A quirk of a PDDL file that was accepted, where it is and what was assumed."""

    path: str
    line: int | None
    message: str

    def __str__(self) -> str:
        where = self.path if self.line is None else f'{self.path}:{self.line}'
        return f'{where}: warning: {self.message}'


Report = Callable[[PddlWarning], None]


@dataclass
class _Scope:
    strict: bool
    report: Report | None
    outer: _Scope | None
    seen: set[PddlWarning] = field(default_factory=set)


_SCOPE: ContextVar[_Scope | None] = ContextVar('cohab_pddl_reading', default=None)


@contextmanager
def reading(strict: bool = False, report: Report | None = None) -> Iterator[None]:
    """PDDL read in this block is strict if ``strict`` (or an enclosing block is).

    ``report`` receives each distinct warning of the files read in the block once (an
    enclosing block's ``report`` receives it too). A process forked inside the block
    inherits it.
    """
    outer = _SCOPE.get()
    token = _SCOPE.set(_Scope(strict or (outer is not None and outer.strict), report, outer))
    try:
        yield
    finally:
        _SCOPE.reset(token)


def default_strict() -> bool:
    """The strictness of PDDL read without an explicit ``strict`` here (False outside blocks)."""
    scope = _SCOPE.get()
    return scope is not None and scope.strict


def report_warnings(warnings: tuple[PddlWarning, ...]) -> None:
    """Hand warnings to the enclosing ``reading`` blocks' callbacks, each warning once."""
    scope = _SCOPE.get()
    for warning in warnings:
        outer = scope
        while outer is not None:
            if warning not in outer.seen:
                outer.seen.add(warning)
                if outer.report is not None:
                    outer.report(warning)
            outer = outer.outer


class Quirks:
    """The quirks met while reading one file: kept as warnings, or raised in strict mode."""

    def __init__(self, path: str, strict: bool) -> None:
        self.path = path
        self.strict = strict
        self.warnings: list[PddlWarning] = []
        self.assumed: set[str] = set()

    def accept(self, node: object, what: str, assumed: str) -> None:
        """Accept the quirk ``what`` at ``node`` by assuming ``assumed``; an error if strict."""
        line = line_of(node)
        if self.strict:
            raise BeliefModelError(f'{what} (strict mode)', self.path, line)
        self.warnings.append(PddlWarning(self.path, line, f'{what}; {assumed}'))

    def require(self, declared: frozenset[str], requirement: str, node: object,
                construct: str) -> None:
        """``construct`` at ``node`` needs ``requirement``: assume it once if not declared."""
        if requirement in declared or requirement in self.assumed:
            return
        self.accept(node, f'{construct} needs {requirement}, not declared in :requirements',
                    f'assumed {requirement}')
        self.assumed.add(requirement)

    def done(self) -> tuple[PddlWarning, ...]:
        """The warnings in line order, reported to the enclosing ``reading`` blocks."""
        out = tuple(sorted(self.warnings, key=lambda w: w.line or 0))
        report_warnings(out)
        return out

    def split_dashes(self, items: MutableSequence[object], start: int = 0) -> None:
        """Read ``-type`` in a typed list as ``- type``, in place (a name starts with a letter)."""
        i = start
        while i < len(items):
            item = items[i]
            if isinstance(item, Token) and len(item) > 1 and item[0] == '-' \
                    and item[1].isalpha():
                self.accept(item, f"'{item!s}': type written against its dash",
                            f"read as '- {item[1:]}'")
                items[i:i + 1] = [Token('-', item.line), Token(item[1:], item.line)]
                i += 1
            i += 1

    def split_domain_dashes(self, root: SList) -> None:
        """``split_dashes`` on a domain's typed lists: types, constants, predicates, variables."""
        for sec in root[2:]:
            if not isinstance(sec, SList) or not sec:
                continue
            if sec[0] in (':types', ':constants'):
                self.split_dashes(sec, 1)
            elif sec[0] == ':predicates':
                for decl in sec[1:]:
                    if isinstance(decl, SList):
                        self.split_dashes(decl, 1)
            elif sec[0] == ':action':
                for key, value in zip(sec[2::2], sec[3::2], strict=False):
                    if key == ':parameters' and isinstance(value, SList):
                        self.split_dashes(value)
                    elif key in (':precondition', ':effect'):
                        self._split_formula_dashes(value)

    def _split_formula_dashes(self, node: object) -> None:
        if not isinstance(node, SList) or not node:
            return
        if node[0] in ('exists', 'forall') and len(node) > 1 and isinstance(node[1], SList):
            self.split_dashes(node[1])
        for sub in node[1:]:
            self._split_formula_dashes(sub)
