"""The copy install's smoke pass (``make test-install``): what only a copy install can show.

The full suite runs against the symlink install; against the copies (.test-install/install,
``COHAB_INSTALL``) these check that every module of every package imports from the copy,
every console script answers ``--help``, the scenarios are found through the ament index, and
one graph with the bundled bag replayed runs to its final plan (scripts/demo.py).
"""

from __future__ import annotations

import importlib
import os
import pkgutil
import subprocess
from pathlib import Path

import pytest
from cohab_bringup.harness import free_domain, ros_env

ROOT = Path(__file__).resolve().parents[1]
INSTALL = Path(os.environ.get('COHAB_INSTALL', ROOT / 'install')).resolve()
PACKAGES = sorted(init.parent.name for init in ROOT.glob('src/*/*/__init__.py')
                  if init.parent.name == init.parent.parent.name)
SCRIPTS = sorted(p for p in INSTALL.glob('*/lib/*/*') if p.is_file() and os.access(p, os.X_OK)
                 and p.parent.name == p.parent.parent.parent.name)
"""The console scripts, where ``ros2 run`` looks: install/<pkg>/lib/<pkg>/<name>."""


def modules(package: str) -> list[str]:
    root = importlib.import_module(package)
    return [package, *(m.name for m in pkgutil.walk_packages(root.__path__, f'{package}.'))]


@pytest.mark.parametrize('package', PACKAGES)
def test_every_module_imports_from_the_install(package: str) -> None:
    for name in modules(package):
        module = importlib.import_module(name)
        path = Path(module.__file__).resolve()
        assert path.is_relative_to(INSTALL) or path.is_relative_to(ROOT / 'src'), name


def test_there_are_console_scripts() -> None:
    names = {p.name for p in SCRIPTS}
    assert {'belief_node', 'recognition_node', 'planner_node', 'world_node', 'graph', 'sim',
            'plan', 'recognize', 'eval', 'replay', 'record'} <= names, sorted(names)


@pytest.mark.parametrize('script', SCRIPTS, ids=lambda p: p.name)
def test_every_console_script_answers_help(script: Path) -> None:
    with free_domain() as domain:
        done = subprocess.run([str(script), '--help'], capture_output=True, text=True,
                              timeout=60, env=ros_env(domain))
    text = done.stdout + done.stderr
    assert done.returncode == 0, text
    assert 'usage' in text.lower() or '--ros-args' in text, text


def test_the_scenarios_come_from_the_ament_index() -> None:
    from ament_index_python.packages import get_package_share_directory
    from cohab_core.scenario import resolve

    share = Path(os.path.abspath(get_package_share_directory('cohab_scenarios')))
    assert share.is_relative_to(INSTALL)
    for name in ('usar', 'usar2', 'usar_eval'):
        assert Path(os.path.abspath(resolve(name))).is_relative_to(share), name


@pytest.mark.ros
def test_a_graph_with_the_bundled_bag_runs_to_its_final_plan() -> None:
    with free_domain() as domain:
        done = subprocess.run([str(ROOT / 'cohab'), 'python', str(ROOT / 'scripts' / 'demo.py')],
                              capture_output=True, text=True, timeout=240,
                              env=ros_env(domain))
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    assert 'MOVE_ROBOT' in done.stdout, done.stdout[-3000:]

