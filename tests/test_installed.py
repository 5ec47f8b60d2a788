"""Every cohab package is imported from the install ``./cohab`` points at, never from src/ itself.

``make test`` runs tests/ twice: against install/ (``--symlink-install``: a package's modules
are its build folder's links to src/) and, in ``make test-install``, against the copy install
.test-install/install (``COHAB_INSTALL``), where they must be the installed copies. There
``colcon test`` runs each package's pytest as ``python -m pytest`` from the package's source
folder, which Python puts first on sys.path, shadowing the install; make test-install sets
PYTHONSAFEPATH=1 against that, and the second test checks it from every package folder.
"""

from __future__ import annotations

import importlib
import os
import subprocess
import sys
from pathlib import Path

import pytest
from ament_index_python.packages import get_package_prefix

ROOT = Path(__file__).resolve().parents[1]
INSTALL = Path(os.environ.get('COHAB_INSTALL', ROOT / 'install')).resolve()
PACKAGES = sorted(init.parent.name for init in ROOT.glob('src/*/*/__init__.py')
                  if init.parent.name == init.parent.parent.name)
"""The workspace's Python packages (src/<name>/<name>/__init__.py)."""
SITE = Path('lib') / f'python{sys.version_info.major}.{sys.version_info.minor}' / 'site-packages'


def expected(package: str) -> Path:
    """The file ``import package`` must load (a symlink install's links: their src/ file)."""
    prefix = Path(get_package_prefix(package))
    copied = prefix / SITE / package / '__init__.py'
    develop = prefix / SITE / f'{package.replace("_", "-")}.egg-link'
    if develop.is_file():
        return (ROOT / 'src' / package / package / '__init__.py').resolve()
    assert copied.is_file(), f'{package}: neither a copy nor a link in {prefix / SITE}'
    return copied


def test_the_packages_are_found_in_the_install() -> None:
    assert PACKAGES and 'cohab_core' in PACKAGES
    for package in [*PACKAGES, 'cohab_msgs', 'cohab_scenarios']:
        assert Path(get_package_prefix(package)).resolve().is_relative_to(INSTALL), package
    assert Path(importlib.import_module('cohab_msgs').__file__).is_relative_to(INSTALL)


@pytest.mark.parametrize('package', PACKAGES)
def test_imported_from_the_install(package: str) -> None:
    module = importlib.import_module(package)
    assert Path(module.__file__).resolve() == expected(package).resolve()


@pytest.mark.parametrize('package', PACKAGES)
def test_imported_from_the_install_in_its_source_folder(package: str) -> None:
    """As colcon test imports it: a Python started in src/<package>/."""
    found = subprocess.run(
        [sys.executable, '-c', f'import {package}; print({package}.__file__)'],
        cwd=ROOT / 'src' / package, capture_output=True, text=True, check=True).stdout
    assert Path(found.strip()).resolve() == expected(package).resolve()
