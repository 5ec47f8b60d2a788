"""Reading the text files users write (scenarios, obs.dat, hyps.dat, profiles): UTF-8 or refused.

``read_text`` is ``Path.read_text`` that turns a file which is not UTF-8 into a
``BeliefModelError`` naming the file, the line and the byte, instead of a UnicodeDecodeError
traceback. OSError (missing, unreadable) stays the caller's to report.
"""

from __future__ import annotations

from pathlib import Path

from .errors import BeliefModelError


def read_text(path: str | Path) -> str:
    """The file's text; BeliefModelError ``file:line: not UTF-8 text ...`` if it is not UTF-8."""
    data = Path(path).read_bytes()
    try:
        return data.decode('utf-8')
    except UnicodeDecodeError as err:
        line = data.count(b'\n', 0, err.start) + 1
        column = err.start - (data.rfind(b'\n', 0, err.start) + 1) + 1
        raise BeliefModelError(f'not UTF-8 text: byte 0x{data[err.start]:02x} at column {column}',
                               str(path), line) from None
