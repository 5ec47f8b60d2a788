"""A scenario agent's PDDL read and grounded (``load_agent``), its names cross-checked.

A scenario names each agent and the shared resources Λ; its problem files declare the
objects. A name the problems do not declare would silently change the plan (a human who is
nobody, a resource nobody can use), so it is refused, naming the scenario key and the file.
"""

from __future__ import annotations

from .errors import BeliefModelError
from .loader import AgentFiles, read_files
from .pddl import Problem
from .scenario import AgentSpec, Scenario
from .task import GroundTask


def load_agent(spec: AgentSpec, scenario: Scenario | None = None) -> AgentFiles:
    """An agent's files (``loader.read_files``); with ``scenario`` its names checked too.

    The ground task is ``.task``; BeliefModelError for a bad file or name.
    """
    files = read_files(spec.domain, spec.problem)
    if scenario is not None:
        check_agent_problem(scenario, spec, files.problem)
    return files


def check_agent_problem(scenario: Scenario, spec: AgentSpec, problem: Problem) -> None:
    """``spec.agent`` and every resource of Λ are objects (or constants) of ``problem``."""
    key = 'robot' if scenario.robot is spec else (
        f'humans[{scenario.humans.index(spec)}]' if spec in scenario.humans else spec.agent)
    if problem.object_type(spec.agent) is None:
        raise BeliefModelError(f'{key}.agent: {spec.agent!r} is not an object of '
                               f'{problem.path}', str(scenario.path))
    missing = [r for r in scenario.resources.objects if problem.object_type(r) is None]
    if missing:
        raise BeliefModelError(f'resources.objects: {", ".join(map(repr, missing))} '
                               f'{"is not an object" if len(missing) == 1 else "are not objects"}'
                               f' of {problem.path} ({key})', str(scenario.path))


def load_agent_task(scenario: Scenario, spec: AgentSpec) -> GroundTask:
    """An agent's ground task from its files, its names checked (``check_agent_problem``)."""
    return load_agent(spec, scenario).task
