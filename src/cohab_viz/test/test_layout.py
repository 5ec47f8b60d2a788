"""The map of a scenario and the positions of its locations."""

from __future__ import annotations

import itertools
import math
import random

import pytest
from cohab_core.errors import BeliefModelError
from cohab_core.scenario import load_scenario
from cohab_viz.layout import (
    SPACING,
    LocationFluent,
    compute_layout,
    load_layout,
    location_fluents,
)

USAR_CONNECTIONS = {
    ('hall1', 'room1'), ('hall2', 'room2'), ('room3', 'room4'), ('hall4', 'room4'),
    ('hall5', 'room5'), ('hall5', 'room7'), ('hall1', 'room6'), ('room6', 'room7'),
    ('hall1', 'hall2'), ('hall2', 'hall3'), ('hall3', 'hall4'), ('hall4', 'hall5'),
    ('room5', 'room8')}


def _gaps(positions: dict[str, tuple[float, float]]) -> list[float]:
    return [math.dist(a, b) for a, b in itertools.combinations(positions.values(), 2)]


def _usar_copy(tmp_path, layout_text: str):
    """The bundled usar scenario in tmp_path, its layout block replaced by ``layout_text``."""
    from cohab_testing.fixtures import USAR

    text = (USAR / 'scenario.yaml').read_text()
    for name in ('domain.pddl', 'commander.pddl', 'robot.pddl'):
        (tmp_path / name).write_text((USAR / name).read_text())
    path = tmp_path / 'scenario.yaml'
    path.write_text(text[:text.index('\nlayout:\n') + 1] + layout_text)
    return load_scenario(path)


# -- the map ------------------------------------------------------------------------------------
def test_the_usar_map(usar_scenario):
    graph, _ = load_layout(usar_scenario)
    assert graph.locations == tuple(sorted(
        [f'room{i}' for i in range(1, 9)] + [f'hall{i}' for i in range(1, 6)]))
    assert set(graph.connections) == {tuple(sorted(c)) for c in USAR_CONNECTIONS}
    assert len(graph.connections) == 13
    assert graph.fluents == (LocationFluent('at', 2, 0, 1),)


def test_location_fluents_come_from_gamma():
    from cohab_core.scenario import ResourceSpec

    spec = ResourceSpec(('mk1',), ('(in ?room {resource})', '(has ?a {resource})',
                                   '(broken {resource})'), ())
    assert location_fluents(spec) == (LocationFluent('in', 2, 1, 0),
                                      LocationFluent('has', 2, 1, 0))


# -- the bundled layouts ----------------------------------------------------------------------
def test_the_usar_layout_is_the_scenarios(usar_scenario):
    graph, positions = load_layout(usar_scenario)
    assert positions == usar_scenario.layout
    assert set(positions) == set(graph.locations)
    halls = [positions[f'hall{i}'] for i in range(1, 6)]
    assert len({y for _, y in halls}) == 1 and [x for x, _ in halls] == sorted(x for x, _ in halls)
    # Figure 2: each room above or below the hall it opens on (room3 behind room4).
    for room, hall in (('room1', 'hall1'), ('room6', 'hall1'), ('room2', 'hall2'),
                       ('room4', 'hall4'), ('room3', 'hall4'), ('room5', 'hall5'),
                       ('room7', 'hall5')):
        assert positions[room][0] == positions[hall][0]
        assert positions[room][1] != positions[hall][1]
    assert positions['room8'][1] == positions['room5'][1]
    assert math.dist(positions['room8'], positions['room5']) == SPACING
    assert min(_gaps(positions)) >= SPACING


@pytest.mark.parametrize('name', ['usar_eval', 'usar2'])
def test_the_other_usar_worlds_use_the_same_layout(usar_scenario, name):
    scenario = load_scenario(name)
    graph, positions = load_layout(scenario)
    assert positions == scenario.layout
    assert positions == {loc: usar_scenario.layout[loc] for loc in graph.locations}
    assert ('room8' in positions) == (name == 'usar2')


# -- the layout block against the map -----------------------------------------------------------
def test_unknown_names_in_the_layout_block_are_an_error(tmp_path):
    scenario = _usar_copy(tmp_path, 'layout:\n  room1: [0, 2]\n  kitchen: [1, 1]\n'
                          '  attic: [2, 2]\n')
    with pytest.raises(BeliefModelError) as info:
        load_layout(scenario)
    message = str(info.value)
    assert message.startswith(f'{scenario.path}: layout: unknown location(s) attic, kitchen')
    assert 'the map has: hall1, hall2' in message


def test_a_partial_layout_is_completed_next_to_the_given_locations(tmp_path, usar_scenario):
    given = {k: v for k, v in usar_scenario.layout.items() if k not in ('room8', 'room3')}
    block = 'layout:\n' + ''.join(f'  {k}: [{x:g}, {y:g}]\n' for k, (x, y) in given.items())
    graph, positions = load_layout(_usar_copy(tmp_path, block))
    assert {k: positions[k] for k in given} == given
    assert set(positions) == set(graph.locations)
    assert min(_gaps(positions)) >= SPACING - 1e-9
    assert math.dist(positions['room8'], positions['room5']) == SPACING  # beside its neighbour
    assert math.dist(positions['room3'], positions['room4']) == SPACING


def test_no_layout_block_computes_every_position(tmp_path):
    graph, positions = load_layout(_usar_copy(tmp_path, ''))
    assert set(positions) == set(graph.locations)
    assert positions['hall1'] == (0.0, 0.0)  # the first location by name
    assert min(_gaps(positions)) >= SPACING - 1e-9
    assert load_layout(_usar_copy(tmp_path, ''))[1] == positions


# -- compute_layout -------------------------------------------------------------------------------
def _random_graph(seed: int) -> tuple[list[str], list[tuple[str, str]]]:
    rng = random.Random(seed)
    names = [f'l{i}' for i in range(rng.randint(1, 25))]
    edges = [(rng.choice(names), rng.choice(names)) for _ in range(rng.randint(0, 40))]
    return names, edges


@pytest.mark.parametrize('seed', range(12))
def test_compute_layout_is_deterministic_and_non_overlapping(seed):
    names, edges = _random_graph(seed)
    positions = compute_layout(names, edges)
    assert set(positions) == set(names)
    assert all(g >= SPACING - 1e-9 for g in _gaps(positions))
    shuffled_names, shuffled_edges = names[:], [(b, a) for a, b in edges]
    random.Random(seed + 100).shuffle(shuffled_names)
    random.Random(seed + 200).shuffle(shuffled_edges)
    assert compute_layout(shuffled_names, shuffled_edges) == positions


def test_compute_layout_places_neighbours_next_to_each_other():
    chain = compute_layout(['a', 'b', 'c', 'd'], [('a', 'b'), ('b', 'c'), ('c', 'd')])
    assert chain == {'a': (0.0, 0.0), 'b': (2.0, 0.0), 'c': (4.0, 0.0), 'd': (6.0, 0.0)}
    star = compute_layout(['hub', 'n1', 'n2', 'n3', 'n4'],
                          [('hub', n) for n in ('n1', 'n2', 'n3', 'n4')], spacing=1.0)
    assert star == {'hub': (0.0, 0.0), 'n1': (1.0, 0.0), 'n2': (0.0, 1.0), 'n3': (0.0, -1.0),
                    'n4': (-1.0, 0.0)}


def test_compute_layout_keeps_fixed_positions_and_separates_components():
    fixed = {'b': (10.0, 10.0)}
    positions = compute_layout(['a', 'b', 'c', 'x', 'y'], [('a', 'b'), ('b', 'c'), ('x', 'y')],
                               fixed)
    assert positions['b'] == (10.0, 10.0)
    assert math.dist(positions['a'], positions['b']) == SPACING
    assert math.dist(positions['c'], positions['b']) == SPACING
    assert positions['x'][0] > max(positions[n][0] for n in 'abc')  # a part no fixed one reaches
    assert min(_gaps(positions)) >= SPACING
    with pytest.raises(ValueError, match='unknown locations: z'):
        compute_layout(['a'], [], {'z': (0.0, 0.0)})
