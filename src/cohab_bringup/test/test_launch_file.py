"""Static checks of launch/cohab.launch.py and config/params.yaml (no launch_ros here)."""

import ast
import py_compile
from pathlib import Path

import yaml

PKG = Path(__file__).resolve().parents[1]
LAUNCH = PKG / 'launch' / 'cohab.launch.py'
PARAMS = PKG / 'config' / 'params.yaml'
NODES = {'belief_node': 'cohab_belief', 'recognition_node': 'cohab_recognition',
         'planner_node': 'cohab_planner'}


def test_launch_file_compiles_and_names_the_nodes(tmp_path: Path) -> None:
    py_compile.compile(str(LAUNCH), cfile=str(tmp_path / 'launch.pyc'), doraise=True)
    tree = ast.parse(LAUNCH.read_text())
    functions = {n.name for n in ast.walk(tree) if isinstance(n, ast.FunctionDef)}
    assert 'generate_launch_description' in functions
    strings = {n.value for n in ast.walk(tree) if isinstance(n, ast.Constant)
               and isinstance(n.value, str)}
    assert set(NODES) <= strings and set(NODES.values()) <= strings
    assert {'scenario', 'params_file', 'namespace', 'params.yaml'} <= strings
    names = {n.id for n in ast.walk(tree) if isinstance(n, ast.Name)}
    assert {'LifecycleNode', 'ChangeState', 'OnStateTransition'} <= names
    imported = {a.name for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) for a in n.names}
    assert 'LifecycleNode' in imported
    keywords = {k.arg for n in ast.walk(tree) if isinstance(n, ast.Call) for k in n.keywords}
    assert {'package', 'executable', 'name', 'namespace', 'parameters'} <= keywords


def test_executables_are_declared_in_setup_py() -> None:
    for exe, package in NODES.items():
        setup = (PKG.parent / package / 'setup.py').read_text()
        assert f'{exe} = {package}.{exe}:main' in setup


def test_params_file_is_a_ros_params_file() -> None:
    data = yaml.safe_load(PARAMS.read_text())
    assert data['/**']['ros__parameters']['scenario'] == 'usar'
    for node in NODES:
        assert isinstance(data[f'/**/{node}']['ros__parameters'], dict)
    planner = data['/**/planner_node']['ros__parameters']
    assert 1 <= planner['horizon'] <= 200
    assert planner['behaviour'] in ('compromise', 'opportunism', 'negotiation', 'custom')
