"""Reading the files users write (scenarios, obs.dat, hyps.dat, profiles): errors in one line.

``check_path`` refuses a path the OS could never open (a NUL byte, a name over
``NAME_MAX`` bytes, a path over ``PATH_MAX`` bytes, characters the file system cannot
encode) with a ``BeliefModelError`` naming the path, clipped to ``SHOWN_PATH`` characters.
``read_text`` is ``Path.read_text`` after that check, and turns a file which is not UTF-8
into a ``BeliefModelError`` naming the file, the line and the byte; other OSErrors
(missing, unreadable) stay the caller's to report. ``parse_yaml`` and ``read_yaml`` are
``yaml.safe_load`` whose every error is one line ``file:line: invalid YAML: what``
(nesting is bounded by ``MAX_YAML_DEPTH``).
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import yaml

from .errors import BeliefModelError

NAME_MAX = 255
"""Longest file name (one path component) in bytes, as on Linux file systems."""
PATH_MAX = 4096
"""Longest path in bytes, the terminating NUL included, as on Linux."""
SHOWN_PATH = 120
"""Longest path shown in an error message; a longer one is clipped in the middle."""
SHOWN_PROBLEM = 200
"""Longest YAML problem text shown in an error message."""
MAX_YAML_DEPTH = 100
"""Deepest nesting of YAML collections read (the composer recurses once a level)."""

_YAML_BREAK = re.compile('\r\n|[\n\r\x85\u2028\u2029]')
"""What YAML counts as a line break (its marks count lines so)."""


def shown(text: object, limit: int = SHOWN_PATH) -> str:
    """``text`` for an error line: control characters escaped, clipped in the middle."""
    out = ''.join(c if c.isprintable() else repr(c)[1:-1] for c in str(text))
    if len(out) > limit:
        head = limit * 2 // 3
        out = f'{out[:head]}...{out[len(out) - (limit - head - 3):]}'
    return out


def check_path(path: str | Path, what: str = 'file') -> Path:
    """``path`` as a Path; BeliefModelError naming it (clipped) if no file can have it."""
    text = os.fspath(path)
    if '\x00' in text:
        raise BeliefModelError(f'{what} name contains a NUL byte', shown(text))
    try:
        data = os.fsencode(text)
    except UnicodeError:
        raise BeliefModelError(f'{what} name has characters the file system cannot encode',
                               shown(text)) from None
    longest = max((len(part) for part in data.split(b'/')), default=0)
    if longest > NAME_MAX:
        raise BeliefModelError(f'{what} name too long: a part of {longest} bytes '
                               f'(at most {NAME_MAX})', shown(text))
    if len(data) >= PATH_MAX:
        raise BeliefModelError(f'{what} path too long: {len(data)} bytes (at most '
                               f'{PATH_MAX - 1})', shown(text))
    return Path(text)


def read_text(path: str | Path) -> str:
    """The file's text; BeliefModelError ``file:line: not UTF-8 text ...`` if it is not UTF-8.

    A path no file can have (``check_path``) is a BeliefModelError naming it.
    """
    data = check_path(path).read_bytes()
    try:
        return data.decode('utf-8')
    except UnicodeDecodeError as err:
        line = data.count(b'\n', 0, err.start) + 1
        column = err.start - (data.rfind(b'\n', 0, err.start) + 1) + 1
        raise BeliefModelError(f'not UTF-8 text: byte 0x{data[err.start]:02x} at column {column}',
                               str(path), line) from None


class _Loader(yaml.SafeLoader):
    """SafeLoader with bounded nesting and construction errors marked with their node."""

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self.depth = 0

    def compose_node(self, parent: object, index: object) -> yaml.Node:
        self.depth += 1
        try:
            if self.depth > MAX_YAML_DEPTH:
                raise yaml.composer.ComposerError(
                    None, None, f'collections nested deeper than {MAX_YAML_DEPTH} levels',
                    self.peek_event().start_mark)
            return super().compose_node(parent, index)
        finally:
            self.depth -= 1

    def construct_object(self, node: yaml.Node, deep: bool = False) -> object:
        try:
            return super().construct_object(node, deep)
        except (ValueError, TypeError, OverflowError) as err:  # e.g. !!int x, 5000 digits
            raise yaml.constructor.ConstructorError(None, None, f'{node.tag}: {err}',
                                                    node.start_mark) from err


def _yaml_line(text: str, index: int) -> int:
    """Line (from 1) of character ``index``, counting line breaks as YAML does."""
    return len(_YAML_BREAK.findall(text, 0, index)) + 1


def _yaml_problem(err: yaml.YAMLError, text: str) -> tuple[str, int | None]:
    """One line saying what is wrong, and the line it is on."""
    if isinstance(err, yaml.reader.ReaderError):
        char = err.character if isinstance(err.character, str) else chr(err.character)
        return (f'unacceptable character #x{ord(char):04x}: {err.reason}',
                _yaml_line(text, err.position))
    if isinstance(err, yaml.MarkedYAMLError):
        mark, context = err.problem_mark or err.context_mark, err.context_mark
        problem = err.problem or err.context or type(err).__name__
        if err.problem and err.context:
            where = f' at line {context.line + 1}' if context and mark and \
                context.line != mark.line else ''
            problem += f' ({err.context}{where})'
        return problem, mark.line + 1 if mark else None
    return str(err), None


def parse_yaml(text: str, path: str | Path) -> object:
    """``yaml.safe_load(text)``; BeliefModelError ``path:line: invalid YAML: ...``, one line."""
    loader = None
    try:
        loader = _Loader(text)  # refuses unprintable characters here
        return loader.get_single_data()
    except yaml.YAMLError as err:
        problem, line = _yaml_problem(err, text)
    except (ValueError, TypeError, RecursionError) as err:  # raised outside a node's construction
        problem, line = f'{type(err).__name__}: {err}', None
    finally:
        if loader is not None:
            loader.dispose()
    raise BeliefModelError(f'invalid YAML: {shown(" ".join(problem.split()), SHOWN_PROBLEM)}',
                           str(path), line)


def read_yaml(path: str | Path) -> object:
    """``parse_yaml`` of a file read by ``read_text`` (OSError stays the caller's)."""
    return parse_yaml(read_text(path), path)
