#!/usr/bin/env python3
"""Print (or ``--write``) the module index of docs/architecture.md: every module, by package.

Each entry is a module's name and the first line of its docstring, between the markers
``<!-- modules: begin -->`` and ``<!-- modules: end -->``; tests/test_docs.py checks that
the document holds what this prints, so a module added, removed or redescribed shows there.

    ./cohab python scripts/module_index.py [--write]
"""

from __future__ import annotations

import argparse
import ast
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DOC = ROOT / 'docs' / 'architecture.md'
BEGIN, END = '<!-- modules: begin -->', '<!-- modules: end -->'


def modules(package: Path) -> list[tuple[str, str]]:
    """(dotted name within the package, first docstring line) of its modules, sorted."""
    code = package / package.name
    out = []
    for path in sorted(code.rglob('*.py')) if code.is_dir() else []:
        if path.stem == '__init__':
            continue
        doc = ast.get_docstring(ast.parse(path.read_text(), str(path))) or ''
        name = '.'.join(path.relative_to(code).with_suffix('').parts)
        out.append((name, doc.strip().splitlines()[0] if doc.strip() else ''))
    return out


def index() -> str:
    """The index as markdown: one list per package that has Python modules."""
    lines = [BEGIN]
    for manifest in sorted(ROOT.glob('src/*/package.xml')):
        found = modules(manifest.parent)
        if not found:
            continue
        lines += ['', f'**`{manifest.parent.name}`**', '']
        lines += [f'- `{name}`: {line}' for name, line in found]
    lines += ['', END]
    return '\n'.join(lines)


def documented(text: str) -> str | None:
    """The index part of the document (markers included), None without the markers."""
    if BEGIN not in text or END not in text:
        return None
    return text[text.index(BEGIN):text.index(END) + len(END)]


def main() -> int:
    """Print the index, or write it into the document."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--write', action='store_true', help='replace the index in the document')
    args = parser.parse_args()
    made = index()
    if not args.write:
        print(made)
        return 0
    text = DOC.read_text()
    old = documented(text)
    if old is None:
        text = text.rstrip('\n') + '\n\n## Every module\n\n' + made + '\n'
    DOC.write_text(text.replace(old, made) if old is not None else text)
    return 0


if __name__ == '__main__':
    sys.exit(main())
