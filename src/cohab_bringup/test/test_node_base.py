"""Every node of the workspace builds on the one node base, ``ScenarioLifecycleNode``."""

from __future__ import annotations

import importlib
from pathlib import Path

from cohab_ros.node_setup import ScenarioLifecycleNode
from rclpy.node import Node

SRC = Path(__file__).resolve().parents[2]


def test_every_node_class_is_a_scenario_lifecycle_node() -> None:
    modules = sorted(SRC.glob('cohab_*/cohab_*/*_node.py'))
    assert len(modules) >= 8, f'{SRC}: not the source tree'
    for path in modules:
        module = importlib.import_module(f'{path.parent.name}.{path.stem}')
        classes = [c for c in vars(module).values() if isinstance(c, type)
                   and issubclass(c, Node) and c.__module__ == module.__name__]
        assert classes, f'{path}: no node class'
        for cls in classes:
            assert issubclass(cls, ScenarioLifecycleNode), \
                f'{path}: {cls.__name__} does not derive from ScenarioLifecycleNode'
