"""The markers of a scene: the USAR map, agents, medkits, plans and goals; another domain."""

from __future__ import annotations

import math
from collections import Counter

import pytest
from cohab_core.execution import PlanView
from cohab_core.plan import Step
from cohab_core.prediction import PredictedPlan
from cohab_core.scenario import load_scenario
from cohab_core.task import Fact, Literal
from cohab_testing.paper_plans import COMPROMISE, OPPORTUNISM
from cohab_viz.markers import (
    GoalView,
    Kind,
    Scene,
    build_markers,
    load_model,
    step_locations,
)


def steps(actions: list[str]) -> tuple[Step, ...]:
    return tuple(Step(i, text.split()[0], tuple(text.split()[1:]))
                 for i, text in enumerate(actions, start=1))


def robot_plan(actions: list[str], origin_step: int = 0) -> PlanView:
    return PlanView('OPTIMAL', origin_step, steps(actions))


def predicted(agent: str, weight: float, plan: tuple[Step, ...]) -> PredictedPlan:
    return PredictedPlan(agent, (), 1.0, weight, plan, len(plan))


def facts(*texts: str) -> tuple[Fact, ...]:
    return tuple(Fact.parse(t) for t in texts)


@pytest.fixture(scope='module')
def usar():
    return load_model(load_scenario('usar'))


def by_ns(markers) -> dict[str, list]:
    out: dict[str, list] = {}
    for m in markers:
        out.setdefault(m.namespace, []).append(m)
    return out


def near(point, location: str, model, radius: float) -> bool:
    x, y = model.positions[location]
    return math.dist(point[:2], (x, y)) <= radius + 1e-9


# -- the map ------------------------------------------------------------------------------------
@pytest.mark.parametrize(('name', 'locations'), [('usar', 13), ('usar_eval', 12)])
def test_the_map(name, locations):
    model = load_model(load_scenario(name))
    ns = by_ns(build_markers(model, Scene()))
    assert len(ns['locations']) == locations and len(ns['location_labels']) == locations
    assert all(m.kind is Kind.SPHERE for m in ns['locations'])
    assert [m.text for m in ns['location_labels']] == list(model.graph.locations)
    for sphere, label in zip(ns['locations'], ns['location_labels'], strict=True):
        assert sphere.position[:2] == model.positions[label.text]
    [lines] = ns['connections']
    assert lines.kind is Kind.LINE_LIST
    assert len(lines.points) == 2 * len(model.graph.connections) == 2 * locations
    segments = {frozenset((lines.points[i][:2], lines.points[i + 1][:2]))
                for i in range(0, len(lines.points), 2)}
    assert segments == {frozenset((model.positions[a], model.positions[b]))
                        for a, b in model.graph.connections}
    assert len({(m.namespace, m.id) for m in ns['locations'] + ns['location_labels']}) \
        == 2 * locations


def test_positions_are_the_layouts(usar):
    ns = by_ns(build_markers(usar, Scene()))
    spheres = {label.text: sphere.position for sphere, label in
               zip(ns['locations'], ns['location_labels'], strict=True)}
    assert spheres['room1'] == (0.0, 2.0, 0.0) and spheres['hall5'] == (8.0, 0.0, 0.0)
    assert {k: p[:2] for k, p in spheres.items()} == usar.positions


# -- agents and resources -------------------------------------------------------------------------
def test_agents_and_medkits_at_the_start(usar):
    ns = by_ns(build_markers(usar, Scene()))
    robot, commander = ns['agents']
    assert (robot.kind, commander.kind) == (Kind.CUBE, Kind.SPHERE)
    assert near(robot.position, 'room1', usar, 0.5)       # robot.pddl's :init
    assert near(commander.position, 'room8', usar, 0.5)   # commander.pddl's :init
    assert [m.text for m in ns['agent_labels']] == ['robot', 'commander']
    mk1, mk2 = ns['resources']
    assert near(mk1.position, 'room2', usar, 0.6) and near(mk2.position, 'room3', usar, 0.6)
    assert [m.text for m in ns['resource_labels']] == ['mk1', 'mk2']


def test_agents_follow_their_states(usar):
    scene = Scene(robot_state=facts('(at robot hall2)', '(at mk1 room2)', '(has robot mk2)',
                                    '(has_medkit robot)'),
                  beliefs={'commander': facts('(at commander room5)', '(at mk1 room2)',
                                              '(at mk2 room3)')})
    ns = by_ns(build_markers(usar, scene))
    robot, commander = ns['agents']
    assert near(robot.position, 'hall2', usar, 0.5)
    assert near(commander.position, 'room5', usar, 0.5)
    mk1, mk2 = ns['resources']
    assert near(mk1.position, 'room2', usar, 0.6)
    # mk2 is held: above the robot, whatever the commander's belief says
    assert mk2.position[:2] == robot.position[:2] and mk2.position[2] > robot.position[2]
    assert ns['resource_labels'][1].text == 'mk2 (robot)'


def test_the_worlds_holders_win(usar):
    scene = Scene(robot_state=facts('(at robot room1)'),  # neither medkit in the robot's state
                  beliefs={'commander': facts('(at commander room2)', '(has commander mk1)')},
                  holders={'mk1': 'commander', 'mk2': 'intruder'})
    ns = by_ns(build_markers(usar, scene))
    commander = ns['agents'][1]
    mk1, mk2 = ns['resources']
    assert mk1.position[:2] == commander.position[:2]
    assert not any(near(mk2.position, loc, usar, 0.9) for loc in usar.positions)
    assert [m.text for m in ns['resource_labels']] == ['mk1 (commander)', 'mk2 (intruder)']
    # without holders, the commander's belief places mk1 in his hands too
    ns = by_ns(build_markers(usar, Scene(beliefs=scene.beliefs)))
    assert ns['resources'][0].position[:2] == ns['agents'][1].position[:2]


# -- the robot's plan ---------------------------------------------------------------------------
def test_the_compromise_plan_as_a_path_with_step_numbers(usar):
    scene = Scene(plan=robot_plan(COMPROMISE))
    ns = by_ns(build_markers(usar, scene))
    [path] = ns['robot_plan']
    assert path.kind is Kind.LINE_STRIP
    route = ['room1', 'hall1', 'hall2', 'hall3', 'hall4', 'room4', 'room3', 'room4', 'hall4',
             'hall3']
    assert [p[:2] for p in path.points] == [
        (usar.positions[loc][0] + 0.12, usar.positions[loc][1] + 0.12) for loc in route]
    labels = ns['robot_plan_steps']
    assert [m.id for m in labels] == list(range(1, 13))
    assert [m.text for m in labels] == [f'{i} {a.split()[0]}'
                                        for i, a in enumerate(COMPROMISE, start=1)]
    after = ['hall1', 'hall2', 'hall3', 'hall4', 'room4', 'room3', 'room3', 'room4', 'hall4',
             'hall3', 'hall3', 'hall3']
    for label, loc in zip(labels, after, strict=True):
        assert near(label.position, loc, usar, 0.2)
    stacked = Counter(m.position for m in labels)
    assert max(stacked.values()) == 1  # labels at one location are stacked, not on top
    assert step_locations(usar, 'robot', steps(COMPROMISE), 'room1') == ('room1', after)


def test_noops_get_no_label_and_executed_steps_fade(usar):
    scene = Scene(robot_state=facts('(at robot room1)'), robot_step=15,
                  plan=robot_plan(OPPORTUNISM, origin_step=0))
    ns = by_ns(build_markers(usar, scene))
    labels = ns['robot_plan_steps']
    assert [m.id for m in labels] == list(range(14, 20))
    assert [m.rgba[3] for m in labels] == [0.35, 0.35, 1.0, 1.0, 1.0, 1.0]
    assert len(ns['robot_plan'][0].points) == 4  # room1, hall1, hall2, hall3


def test_a_plan_without_moves_has_no_path(usar):
    scene = Scene(plan=robot_plan(['noop', 'noop']))
    ns = by_ns(build_markers(usar, scene))
    assert 'robot_plan' not in ns and 'robot_plan_steps' not in ns


# -- the humans -------------------------------------------------------------------------------
def test_predicted_plans_alpha_is_their_weight(usar):
    plan = steps(['move commander room8 room5', 'move commander room5 hall5',
                  'move_reverse commander hall5 hall4'])
    scene = Scene(predicted=(predicted('commander', 0.25, plan),
                             predicted('commander', 0.75, plan[:2])))
    ns = by_ns(build_markers(usar, scene))
    first, second = ns['predicted_plans']
    assert (first.rgba[3], second.rgba[3]) == (0.25, 0.75)
    assert len(first.points) == 4 and len(second.points) == 3
    assert near(first.points[0], 'room8', usar, 0.2)
    assert near(first.points[-1], 'hall4', usar, 0.2)


def test_goal_posteriors_at_their_locations(usar):
    def goal(loc: str) -> tuple[Literal, ...]:
        return (Literal(Fact('conducted_triage', ('commander', loc))),
                Literal(Fact('has_medkit', ('commander',)), False))

    scene = Scene(goals=(GoalView('commander', goal('room1'), 0.7),
                         GoalView('commander', goal('hall3'), 0.3)))
    ns = by_ns(build_markers(usar, scene))
    room1, hall3 = ns['goals']
    assert room1.position[:2] == usar.positions['room1'] and room1.rgba[3] == 0.7
    assert hall3.position[:2] == usar.positions['hall3'] and hall3.rgba[3] == 0.3
    assert [m.text for m in ns['goal_labels']] == ['commander 0.70', 'commander 0.30']


def test_every_marker_has_a_unique_id_in_its_namespace(usar):
    scene = Scene(plan=robot_plan(COMPROMISE),
                  predicted=(predicted('commander', 1.0, steps(
                      ['move commander room8 room5'])),))
    markers = build_markers(usar, scene)
    assert len({(m.namespace, m.id) for m in markers}) == len(markers)
    assert build_markers(usar, scene) == markers  # deterministic


def test_two_humans_have_their_own_colours():
    model = load_model(load_scenario('usar2'))
    ns = by_ns(build_markers(model, Scene()))
    assert [m.text for m in ns['agent_labels']] == ['robot', 'commander', 'medic']
    assert len({m.rgba for m in ns['agents']}) == 3
    assert near(ns['agents'][2].position, 'room7', model, 0.5)


# -- another domain: nothing is USAR-specific ----------------------------------------------------
DOMAIN = """(define (domain depot)
  (:requirements :strips :typing)
  (:types bot crate - thing thing bay - object)
  (:predicates (in ?t - thing ?b - bay) (lane ?a ?b - bay) (carries ?r - bot ?c - crate))
  (:action drive :parameters (?r - bot ?a ?b - bay)
    :precondition (and (in ?r ?a) (lane ?a ?b)) :effect (and (in ?r ?b) (not (in ?r ?a))))
  (:action lift :parameters (?r - bot ?c - crate ?b - bay)
    :precondition (and (in ?r ?b) (in ?c ?b))
    :effect (and (carries ?r ?c) (not (in ?c ?b)))))
"""
PROBLEM = """(define (problem {agent}) (:domain depot)
  (:objects {agent} - bot c1 - crate north south east - bay)
  (:init (in {agent} {start}) (in c1 east) (lane north south) (lane south east))
  (:goal (carries {agent} c1)))
"""
SCENARIO = """name: depot
domain: domain.pddl
humans:
  - agent: worker
    problem: worker.pddl
robot: {agent: bot1, problem: bot1.pddl}
resources:
  objects: [c1]
  influences: ["(in {resource} ?b)"]
  in_use: ["(carries ?agent {resource})"]
layout:
  south: [0, 0]
"""


def test_another_domain(write):
    write('domain.pddl', DOMAIN)
    write('worker.pddl', PROBLEM.format(agent='worker', start='east'))
    write('bot1.pddl', PROBLEM.format(agent='bot1', start='north'))
    model = load_model(load_scenario(write('scenario.yaml', SCENARIO)))
    assert model.graph.locations == ('east', 'north', 'south')
    assert model.graph.connections == (('east', 'south'), ('north', 'south'))
    assert model.positions['south'] == (0.0, 0.0)
    scene = Scene(plan=robot_plan(['drive bot1 north south', 'drive bot1 south east',
                                       'lift bot1 c1 east']),
                  holders={'c1': 'worker'})
    ns = by_ns(build_markers(model, scene))
    assert len(ns['locations']) == 3 and len(ns['connections'][0].points) == 4
    assert near(ns['agents'][0].position, 'north', model, 0.5)
    assert near(ns['agents'][1].position, 'east', model, 0.5)
    assert [p[:2] for p in ns['robot_plan'][0].points] == [
        (model.positions[b][0] + 0.12, model.positions[b][1] + 0.12)
        for b in ('north', 'south', 'east')]
    assert ns['resources'][0].position[:2] == ns['agents'][1].position[:2]
