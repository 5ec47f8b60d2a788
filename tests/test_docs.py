"""docs/architecture.md names every module of every package, as scripts/module_index.py says."""

from __future__ import annotations

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _module_index():
    spec = importlib.util.spec_from_file_location('module_index', ROOT / 'scripts' /
                                                  'module_index.py')
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_architecture_names_every_module() -> None:
    index = _module_index()
    documented = index.documented(index.DOC.read_text())
    assert documented is not None, 'docs/architecture.md has no module index'
    assert documented == index.index(), (
        'docs/architecture.md: the module index is out of date; run '
        './cohab python scripts/module_index.py --write')


def test_a_module_left_out_is_seen(tmp_path: Path) -> None:
    index = _module_index()
    package = tmp_path / 'cohab_x'
    (package / 'cohab_x').mkdir(parents=True)
    (package / 'cohab_x' / 'thing.py').write_text('"""Does one thing."""\n')
    (package / 'cohab_x' / 'bare.py').write_text('x = 1\n')
    assert index.modules(package) == [('bare', ''), ('thing', 'Does one thing.')]
