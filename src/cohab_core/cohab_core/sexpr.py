"""A Lisp reader for PDDL that keeps line numbers.

Fast Downward's own reader drops positions; this one yields the same nested lists of
lower-cased tokens (so FD's ``parsing_functions`` accept them unchanged) but every
token and list remembers the line it started on. Lists nest at most ``MAX_DEPTH`` deep,
so that no reader of the tree (our checks, FD's translator) runs out of stack.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

from .errors import BeliefModelError
from .textfile import check_path

MAX_DEPTH = 100
"""Deepest nesting of lists read (the whole file is level 1)."""


class Token(str):
    """A lower-cased PDDL token with the line it came from."""

    line: int

    def __new__(cls, text: str, line: int) -> Token:  # noqa: D102
        token = super().__new__(cls, text)
        token.line = line
        return token


class SList(list):
    """A parenthesised list with the line of its opening parenthesis."""

    line: int = 0


SExpr = Token | SList


def _tokens(text: str, path: str) -> Iterator[Token]:
    for number, raw in enumerate(text.splitlines(), start=1):
        code = raw.split(';', 1)[0]
        if not code.isascii():
            raise BeliefModelError('non-ASCII character outside a comment', path, number)
        code = code.replace('(', ' ( ').replace(')', ' ) ').replace('?', ' ?')
        for word in code.split():
            yield Token(word.lower(), number)


def parse(text: str, path: str = '<string>') -> SList:
    """Read one top-level s-expression; raise BeliefModelError on bad or too deep nesting."""
    stack: list[SList] = []
    result: SList | None = None
    for token in _tokens(text, path):
        if result is not None:
            raise BeliefModelError(f'unexpected {token!s} after the closing parenthesis',
                                   path, token.line)
        if token == '(':
            if len(stack) >= MAX_DEPTH:
                raise BeliefModelError(f'lists nested deeper than {MAX_DEPTH} levels', path,
                                       token.line)
            node = SList()
            node.line = token.line
            if stack:
                stack[-1].append(node)
            stack.append(node)
        elif token == ')':
            if not stack:
                raise BeliefModelError("unbalanced ')'", path, token.line)
            done = stack.pop()
            if not stack:
                result = done
        elif not stack:
            raise BeliefModelError(f"expected '(' but found {token!s}", path, token.line)
        else:
            stack[-1].append(token)
    if stack:
        raise BeliefModelError(f"missing ')' for the list opened here ({len(stack)} open)",
                               path, stack[-1].line)
    if result is None:
        raise BeliefModelError('empty file', path, 1)
    return result


def parse_file(path: str | Path) -> SList:
    """Read a PDDL file; unreadable files raise BeliefModelError naming them."""
    try:
        text = check_path(path).read_text(encoding='latin-1')
    except OSError as err:
        raise BeliefModelError(f'cannot read file: {err.strerror}', str(path)) from err
    return parse(text, str(path))


def line_of(node: object, default: int | None = None) -> int | None:
    """Line of a token or list produced by this reader, else ``default``."""
    return getattr(node, 'line', default)
