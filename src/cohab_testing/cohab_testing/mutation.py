"""Byte- and word-level mutations of text files, for fuzz tests of the loaders.

``mutate`` applies a list of edits (``('delete', pos, n)``, ``('insert', pos, token)``,
``('word-swap', pos, pos)``, ``('long', pos, token, times)``, ``('nest', pos, opener, depth)``
...) to a file's bytes; positions are taken modulo the length of the text. The tests draw the
edits (hypothesis strategies stay in the tests: this module has no test dependency).
"""

from __future__ import annotations

import re

BYTES = [b'\n', b'\r', b'\r\n', b'\t', b'\x0b', b'\x0c', b'\x00', b'\x1c', b'\x85', b'\xff',
         b'\xfe', b'\xc3\x28', b'\xe2\x80\xa8', b'\xed\xa0\x80', b'\xef\xbb\xbf', b'\xc3\xa4',
         b'\x1b[2J', b' ']
"""Line breaks Python's splitlines knows, NUL, invalid and odd UTF-8, a BOM, ANSI escapes."""

LISP_WORDS = re.compile(rb'\(|\)|[^\s()]+|\s+')
"""Words of PDDL: parentheses, atoms and runs of blanks."""


def mutate(data: bytes, ops: list[tuple], words: re.Pattern[bytes] = LISP_WORDS,
           spaced: bool = True) -> bytes:
    """``data`` with the edits applied in order.

    ``words`` splits the text for the word edits; ``spaced`` pads an inserted token with
    blanks (so it stays a word of its own).
    """
    for kind, *args in ops:
        n = len(data) + 1
        if kind.startswith('word-'):
            parts = words.findall(data) or [b'']
            i = args[0] % len(parts)
            if kind == 'word-delete':
                del parts[i:i + args[1]]
            elif kind == 'word-duplicate':
                parts[i:i] = parts[i:i + args[1]]
            elif kind == 'word-replace':
                parts[i] = args[1]
            else:
                j = args[1] % len(parts)
                parts[i], parts[j] = parts[j], parts[i]
            data = b''.join(parts)
        elif kind == 'delete':
            i = args[0] % n
            data = data[:i] + data[i + args[1]:]
        elif kind == 'duplicate':
            i = args[0] % n
            data = data[:i] + data[i:i + args[1]] + data[i:]
        elif kind == 'swap':
            i, j = sorted((args[0] % n, args[1] % n))
            k = min(args[2], j - i)
            data = data[:i] + data[j:j + k] + data[i + k:j] + data[i:i + k] + data[j + k:]
        elif kind == 'insert':
            i = args[0] % n
            pad = b' ' if spaced else b''
            data = data[:i] + pad + args[1] + pad + data[i:]
        elif kind == 'replace':
            i = args[0] % n
            data = data[:i] + args[2] + data[i + args[1]:]
        elif kind == 'long':
            i = args[0] % n
            data = data[:i] + args[1] * args[2] + data[i:]
        else:  # nest: the list opened at or after the position, inside ``depth`` others
            i = data.find(b'(', args[0] % n)
            j = _closing(data, i) if i >= 0 else -1
            if j >= 0:
                data = data[:i] + args[1] * args[2] + data[i:j + 1] + b')' * args[2] \
                    + data[j + 1:]
    return data


def _closing(data: bytes, start: int) -> int:
    """Index of the ')' closing the '(' at ``start``, -1 if none (comments not skipped)."""
    depth = 0
    for k in range(start, len(data)):
        depth += {40: 1, 41: -1}.get(data[k], 0)
        if depth == 0:
            return k
    return -1
