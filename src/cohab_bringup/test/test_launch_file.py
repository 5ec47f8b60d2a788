"""Checks of launch/cohab.launch.py and config/params.yaml (no launch, launch_ros here)."""

import ast
import importlib.util
import os
import py_compile
import sys
import types
from pathlib import Path

import pytest
import yaml
from ament_index_python.packages import get_package_prefix, get_package_share_directory
from cohab_core.scenario import resolve

PKG = Path(get_package_share_directory('cohab_bringup'))
LAUNCH = PKG / 'launch' / 'cohab.launch.py'
PARAMS = PKG / 'config' / 'params.yaml'
USAR2 = resolve('usar2').parent
NODES = {'belief_node': 'cohab_belief', 'recognition_node': 'cohab_recognition',
         'planner_node': 'cohab_planner', 'viz_node': 'cohab_viz'}


def test_launch_file_compiles_and_names_the_nodes(tmp_path: Path) -> None:
    py_compile.compile(str(LAUNCH), cfile=str(tmp_path / 'launch.pyc'), doraise=True)
    tree = ast.parse(LAUNCH.read_text())
    functions = {n.name for n in ast.walk(tree) if isinstance(n, ast.FunctionDef)}
    assert 'generate_launch_description' in functions
    strings = {n.value for n in ast.walk(tree) if isinstance(n, ast.Constant)
               and isinstance(n.value, str)}
    assert set(NODES) <= strings and set(NODES.values()) <= strings
    assert {'scenario', 'params_file', 'namespace', 'agents', 'viz', 'params.yaml'} <= strings
    assert {'cohab_bringup', 'lifecycle_manager', 'bringup', '--once'} <= strings
    names = {n.id for n in ast.walk(tree) if isinstance(n, ast.Name)}
    assert {'LifecycleNode', 'Node'} <= names
    imported = {a.name for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) for a in n.names}
    assert {'LifecycleNode', 'Node'} <= imported
    keywords = {k.arg for n in ast.walk(tree) if isinstance(n, ast.Call) for k in n.keywords}
    assert {'package', 'executable', 'name', 'namespace', 'parameters'} <= keywords


def test_executables_are_installed_where_ros2_run_looks() -> None:
    for exe, package in {**NODES, 'lifecycle_manager': 'cohab_bringup'}.items():
        assert os.access(Path(get_package_prefix(package)) / 'lib' / package / exe, os.X_OK)


def test_params_file_is_a_ros_params_file() -> None:
    data = yaml.safe_load(PARAMS.read_text())
    assert data['/**']['ros__parameters']['scenario'] == 'usar'
    for node in NODES:
        assert isinstance(data[f'/**/{node}']['ros__parameters'], dict)
    planner = data['/**/planner_node']['ros__parameters']
    assert 0 <= planner['horizon'] <= 200  # 0: the scenario's parameters.horizon
    assert planner['behaviour'] in ('compromise', 'opportunism', 'negotiation', 'custom')


# -- the launch file run against stand-ins for launch and launch_ros (not installable here) --
class _Action:
    """Records how a launch action was made."""

    def __init__(self, *args: object, **kwargs: object) -> None:
        self.args, self.kwargs = args, kwargs


class _LaunchConfiguration(_Action):
    def perform(self, context: dict[str, str]) -> str:
        return context[self.args[0]]


def _launch_module(monkeypatch: pytest.MonkeyPatch) -> types.ModuleType:
    """cohab.launch.py imported with launch and launch_ros replaced by recorders."""
    stubs = {
        'launch': {'LaunchContext': dict, 'LaunchDescription': _Action},
        'launch.actions': {n: type(n, (_Action,), {}) for n in (
            'DeclareLaunchArgument', 'OpaqueFunction')},
        'launch.conditions': {'IfCondition': _Action},
        'launch.substitutions': {'LaunchConfiguration': _LaunchConfiguration},
        'launch_ros': {}, 'launch_ros.actions': {n: type(n, (_Action,), {}) for n in (
            'LifecycleNode', 'Node')},
    }
    for name, attrs in stubs.items():
        module = types.ModuleType(name)
        module.__dict__.update(attrs)
        monkeypatch.setitem(sys.modules, name, module)
    spec = importlib.util.spec_from_file_location('cohab_launch', LAUNCH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _actions(monkeypatch: pytest.MonkeyPatch, **arguments: str) -> list[_Action]:
    """The actions the launch file makes for these arguments (defaults otherwise)."""
    module = _launch_module(monkeypatch)
    description = module.generate_launch_description()
    entities = description.args[0]
    context = {e.args[0]: e.kwargs['default_value'] for e in entities
               if type(e).__name__ == 'DeclareLaunchArgument'}
    assert set(arguments) <= set(context)
    context.update(arguments)
    opaque = [e for e in entities if type(e).__name__ == 'OpaqueFunction']
    assert len(opaque) == 1
    return opaque[0].kwargs['function'](context)


def _launched(monkeypatch: pytest.MonkeyPatch, **arguments: str) -> list[dict]:
    """The LifecycleNodes the launch file makes for these arguments (defaults otherwise).

    Last comes the one lifecycle manager, which brings exactly these nodes up, in order.
    """
    actions = _actions(monkeypatch, **arguments)
    nodes = [a.kwargs for a in actions if type(a).__name__ == 'LifecycleNode']
    managers = [a.kwargs for a in actions if type(a).__name__ == 'Node']
    assert len(managers) == 1 and type(actions[-1]).__name__ == 'Node'
    manager = managers[0]
    assert (manager['package'], manager['executable']) == ('cohab_bringup', 'lifecycle_manager')
    assert manager['arguments'][0] == 'bringup'
    assert [a for a in manager['arguments'][1:] if a.startswith('/')] == [
        f"{n['namespace']}/{n['name']}" for n in nodes]
    assert manager['namespace'] == nodes[-1]['namespace']  # the graph's
    assert manager['condition'].args[0].args == ('autostart',)
    return nodes


def test_launch_file_runs_one_belief_node_per_human(monkeypatch: pytest.MonkeyPatch) -> None:
    nodes = _launched(monkeypatch, scenario=str(USAR2))
    assert [(n['name'], n['namespace']) for n in nodes] == [
        ('belief_node', '/commander'), ('belief_node', '/medic'), ('recognition_node', ''),
        ('planner_node', ''), ('viz_node', '')]
    for node, agent in zip(nodes[:2], ('commander', 'medic'), strict=True):
        assert node['remappings'] == [('belief/state', '/belief/state'),
                                      ('human/observations', '/human/observations')]
        assert node['parameters'][1] == {'scenario': str(USAR2), 'agent': agent}
    assert 'remappings' not in nodes[2]


def test_launch_file_agents_and_namespace(monkeypatch: pytest.MonkeyPatch) -> None:
    nodes = _launched(monkeypatch, scenario=str(USAR2), agents='medic', namespace='team')
    assert [(n['name'], n['namespace']) for n in nodes] == [
        ('belief_node', '/team/medic'), ('recognition_node', '/team'), ('planner_node', '/team'),
        ('viz_node', '/team')]
    assert nodes[0]['remappings'] == [('belief/state', '/team/belief/state'),
                                      ('human/observations', '/team/human/observations')]
    with pytest.raises(ValueError, match='nurse'):
        _launched(monkeypatch, scenario=str(USAR2), agents='medic,nurse')


def test_launch_file_keeps_one_root_belief_node_for_one_human(
        monkeypatch: pytest.MonkeyPatch) -> None:
    nodes = _launched(monkeypatch, scenario=str(resolve('usar').parent))
    assert [(n['name'], n['namespace']) for n in nodes] == [
        ('belief_node', ''), ('recognition_node', ''), ('planner_node', ''), ('viz_node', '')]
    assert nodes[0]['parameters'][1] == {'scenario': str(resolve('usar').parent)}
    assert not nodes[0]['remappings']


def test_launch_file_viz_false_leaves_the_viz_node_out(monkeypatch: pytest.MonkeyPatch) -> None:
    nodes = _launched(monkeypatch, scenario=str(resolve('usar').parent), viz='false')
    assert [n['name'] for n in nodes] == ['belief_node', 'recognition_node', 'planner_node']


def _manager_arguments(actions: list[_Action]) -> list[str]:
    """The command line of the launch's one lifecycle manager."""
    managers = [a for a in actions if type(a).__name__ == 'Node']
    assert len(managers) == 1
    assert managers[0].kwargs['executable'] == 'lifecycle_manager'
    return managers[0].kwargs['arguments']


def test_launch_file_respawn_restarts_and_the_manager_stays(
        monkeypatch: pytest.MonkeyPatch) -> None:
    actions = _actions(monkeypatch, respawn='true', respawn_delay='30')
    nodes = [a for a in actions if type(a).__name__ == 'LifecycleNode']
    assert [n.kwargs['name'] for n in nodes] == ['belief_node', 'recognition_node',
                                                 'planner_node', 'viz_node']
    for node in nodes:
        assert node.kwargs['respawn'] is True and node.kwargs['respawn_delay'] == 30.0
    # no --once: the manager keeps walking the nodes and brings a restarted one back up
    assert _manager_arguments(actions) == ['bringup', '/belief_node', '/recognition_node',
                                           '/planner_node', '/viz_node']


def test_launch_file_without_respawn_brings_up_once(monkeypatch: pytest.MonkeyPatch) -> None:
    actions = _actions(monkeypatch)
    nodes = [a for a in actions if type(a).__name__ == 'LifecycleNode']
    assert nodes and not any('respawn' in n.kwargs for n in nodes)
    assert _manager_arguments(actions) == ['bringup', '/belief_node', '/recognition_node',
                                           '/planner_node', '/viz_node', '--once']
    with pytest.raises(ValueError, match='respawn_delay'):
        _actions(monkeypatch, respawn='true', respawn_delay='soon')
