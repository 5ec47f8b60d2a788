"""Every package.xml names what its package imports, and imports point down the layers.

The imports of a package's modules and launch files (``src/<pkg>/<pkg>/``, ``launch/``) must
be run dependencies (``exec_depend`` / ``depend``); its tests may also use ``test_depend``s.
A cohab package or a ROS package (one on the ament index, or launch / launch_ros, which are
not installable here) is declared under its own name; other Python modules under their
rosdep key, or, for those that only pip provides, in a ``<!-- pip: ... -->`` comment.
Package modules import only packages of a lower layer (docs/architecture.md).
"""

from __future__ import annotations

import ast
import re
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from ament_index_python.packages import get_packages_with_prefixes

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = sorted(p.parent.name for p in ROOT.glob('src/*/package.xml'))

LAYER = {
    'cohab_msgs': 0, 'cohab_scenarios': 0, 'cohab_testing': 0,
    'cohab_core': 1,
    'cohab_ros': 2,
    'cohab_belief': 3,
    'cohab_viz': 3,
    'cohab_executive': 3,
    'cohab_recognition': 4,
    'cohab_planner': 5,
    'cohab_sim': 5,
    'cohab_bringup': 6,
    'cohab_eval': 6,
}
"""Package -> layer: a package's modules import only packages of a lower layer."""

ROSDEP = {'yaml': 'python3-yaml', 'numpy': 'python3-numpy', 'pytest': 'python3-pytest',
          'hypothesis': 'python3-hypothesis', 'ruamel': 'python3-ruamel.yaml',
          'matplotlib': 'python3-matplotlib', 'tqdm': 'python3-tqdm'}
"""Third-party import -> its rosdep key."""
PIP = {'ortools': 'ortools', 'fast_downward': 'fast-downward-translate', 'rosbags': 'rosbags'}
"""Third-party import with no rosdep key -> the pip distribution a package.xml comment names."""
ROS_NOT_HERE = {'launch', 'launch_ros'}
"""ROS packages the PyPI wheels lack (test_launch_file.py stands in for them)."""


def manifest(package: str) -> tuple[dict[str, set[str]], str]:
    """The package.xml's dependencies by tag, and its comments' text."""
    path = ROOT / 'src' / package / 'package.xml'
    deps: dict[str, set[str]] = {}
    for element in ET.parse(path).getroot():
        if isinstance(element.tag, str) and element.tag.endswith('depend'):
            deps.setdefault(element.tag, set()).add((element.text or '').strip())
    comments = ' '.join(re.findall(r'<!--(.*?)-->', path.read_text(), re.S))
    return deps, comments


def imports(files: list[Path]) -> dict[str, str]:
    """Top-level module imported -> where (file:line), absolute imports only."""
    found: dict[str, str] = {}
    for path in files:
        shown = path.relative_to(ROOT) if path.is_relative_to(ROOT) else path.name
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            names = []
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module]
            for name in names:
                found.setdefault(name.split('.')[0], f'{shown}:{node.lineno}')
    return {name: where for name, where in found.items()
            if name not in sys.stdlib_module_names and name != '__future__'}


def code_files(package: str) -> list[Path]:
    src = ROOT / 'src' / package
    return sorted((src / package).rglob('*.py')) + sorted(src.glob('launch/*.py'))


def package_tests(package: str) -> list[Path]:
    return sorted((ROOT / 'src' / package / 'test').rglob('*.py'))


def undeclared(package: str, found: dict[str, str], declared: set[str],
               comments: str) -> list[str]:
    ros = set(get_packages_with_prefixes()) | ROS_NOT_HERE | set(PACKAGES)
    missing = []
    for name, where in sorted(found.items()):
        if name == package:
            continue
        if name in ros:
            key = name
        elif name in ROSDEP:
            key = ROSDEP[name]
        elif name in PIP:
            if PIP[name] not in comments:
                missing.append(f'{where}: {name} (pip {PIP[name]}, no <!-- pip: --> comment)')
            continue
        else:
            missing.append(f'{where}: {name} (unknown to tests/test_package_deps.py)')
            continue
        if key not in declared:
            missing.append(f'{where}: {name} (declare {key})')
    return missing


def test_every_package_has_a_layer() -> None:
    assert set(LAYER) == set(PACKAGES)


@pytest.mark.parametrize('package', PACKAGES)
def test_imports_are_declared(package: str) -> None:
    deps, comments = manifest(package)
    run = deps.get('exec_depend', set()) | deps.get('depend', set())
    missing = undeclared(package, imports(code_files(package)), run, comments)
    missing += undeclared(package, imports(package_tests(package)),
                          run | deps.get('test_depend', set()), comments)
    assert not missing, f'{package}/package.xml lacks:\n' + '\n'.join(missing)


@pytest.mark.parametrize('package', PACKAGES)
def test_imports_point_down(package: str) -> None:
    upward = [f'{where}: {name}' for name, where in imports(code_files(package)).items()
              if name in LAYER and name != package and LAYER[name] >= LAYER[package]]
    assert not upward, f'{package} (layer {LAYER[package]}) imports from its layer or above:\n' \
        + '\n'.join(upward)


@pytest.mark.parametrize('package', [p for p in PACKAGES
                                     if (ROOT / 'src' / p / 'setup.py').is_file()])
def test_colcon_test_runs_pytest(package: str) -> None:
    """An ament_python package is tested with pytest only if its tests_require names it."""
    assert re.search(r"tests_require=\[[^\]]*'pytest'", (ROOT / 'src' / package /
                                                        'setup.py').read_text())


def test_the_checks_catch_an_undeclared_import(tmp_path: Path) -> None:
    module = tmp_path / 'mod.py'
    module.write_text('import rclpy\nfrom cohab_core import pddl\nimport yaml\nimport ortools\n')
    missing = undeclared('cohab_x', imports([module]), {'python3-yaml'}, 'pip: something')
    assert missing == ['mod.py:2: cohab_core (declare cohab_core)',
                       'mod.py:4: ortools (pip ortools, no <!-- pip: --> comment)',
                       'mod.py:1: rclpy (declare rclpy)']


def test_the_architecture_lists_every_package() -> None:
    for doc in ('README.md', 'docs/architecture.md'):
        text = (ROOT / doc).read_text()
        assert not [p for p in PACKAGES if f'`{p}`' not in text], doc


TEST_ONLY = {'pytest', 'hypothesis', 'cohab_testing'}
"""What only tests import (cohab_testing is the tests' own package)."""


@pytest.mark.parametrize('package', [p for p in PACKAGES if p != 'cohab_testing'])
def test_no_module_of_a_package_imports_test_code(package: str) -> None:
    found = imports(code_files(package))
    used = [f'{where}: {name}' for name, where in sorted(found.items()) if name in TEST_ONLY]
    assert not used, f'{package} imports test code:\n' + '\n'.join(used)


NODE_SIDE = {'rclpy', 'cohab_msgs', 'cohab_ros'}
"""What only node-side modules import (docs/architecture.md, Import rules)."""


def import_rules() -> dict[str, tuple[set[str], set[str] | None]]:
    """Package -> (what it may import of cohab and rclpy, its node-side modules or None).

    Read from the table of docs/architecture.md; None: every module is node-side.
    """
    text = (ROOT / 'docs' / 'architecture.md').read_text()
    table = text[text.index('## Import rules'):]
    rules = {}
    for line in table.splitlines():
        cells = [c.strip() for c in line.strip().strip('|').split('|')]
        if len(cells) != 3 or not cells[0].startswith('`cohab_'):
            continue
        allowed = set(re.findall(r'`(cohab_\w+)`', cells[1])) | (
            {'rclpy'} if 'rclpy' in cells[1] else set())
        side = None if cells[2] == 'all' else set(re.findall(r'`(\w+)`', cells[2]))
        rules[cells[0].strip('`')] = (allowed, side)
    return rules


def module_imports(path: Path) -> set[str]:
    """The cohab and rclpy modules (dotted) one file imports.

    ``from cohab_x import y`` counts ``cohab_x`` and, if y is a module of it, ``cohab_x.y``.
    """
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found.add(node.module)
            top = node.module.split('.')[0]
            found |= {f'{node.module}.{alias.name}' for alias in node.names
                      if (ROOT / 'src' / top / Path(*node.module.split('.'))
                          / f'{alias.name}.py').is_file()}
    return {n for n in found if n.split('.')[0] == 'rclpy' or n.startswith('cohab_')}


def test_the_import_rules_name_every_package() -> None:
    assert set(import_rules()) == set(PACKAGES)


@pytest.mark.parametrize('package', PACKAGES)
def test_imports_follow_the_documented_rules(package: str) -> None:
    allowed, side = import_rules()[package]
    wrong = []
    for path in code_files(package):
        node_side = side is None or path.stem.endswith('_node') or path.stem in side
        for name in sorted(module_imports(path)):
            top = name.split('.')[0]
            where = f'{path.relative_to(ROOT)}: {name}'
            if top == package:
                continue
            if top not in allowed:
                wrong.append(f'{where} (not among what {package} may import)')
            elif top in NODE_SIDE and not node_side:
                wrong.append(f'{where} (only node-side modules import {top})')
            elif name.split('.')[-1].endswith('_node') and top.startswith('cohab_'):
                wrong.append(f"{where} (another package's node module)")
    assert not wrong, '\n'.join(wrong)


def test_the_rules_catch_a_forbidden_import(tmp_path: Path) -> None:
    module = tmp_path / 'mod.py'
    module.write_text('from cohab_sim.world_node import WorldNode\nimport rclpy.node\n'
                      'from cohab_sim import world_node, world\n')
    assert module_imports(module) == {'cohab_sim', 'cohab_sim.world_node', 'cohab_sim.world',
                                      'rclpy.node'}
