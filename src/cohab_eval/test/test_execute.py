"""Execution (F of section 4.2) on hand-built plans in the usar_eval world.

The world: the human in room7, the robot in room1, mk1 in room2, mk2 in room3. Agents act in
name order within a step (``human`` before ``robot``). Plans are written as PDDL actions and
turned into Operators of the world's task; ``noop`` is a robot NOOP.
"""

from __future__ import annotations

import pytest
from cohab_core.task import Fact, Operator
from cohab_core.world_step import Conflict
from cohab_eval.execute import execute
from cohab_eval.instances import generate_set, robot_dir
from cohab_eval.protocol import robot_side, world_of
from cohab_recognition.benchmark import load_instance
from cohab_sim.world import World

HUMAN_MK1 = ('(move human room7 room6)', '(move human room6 hall1)', '(move human hall1 hall2)',
             '(move_reverse human hall2 room2)', '(pick_up_medkit human mk1 room2)')
"""The human walks to room2 and picks mk1 up at step 5 (and keeps it)."""
HUMAN_MK2 = ('(move human room7 hall5)', '(move_reverse human hall5 hall4)',
             '(move_reverse human hall4 room4)', '(move_reverse human room4 room3)',
             '(pick_up_medkit human mk2 room3)', '(conduct_triage human room3)',
             '(drop_off human mk2 room3)')
"""The human uses mk2 only (triage in room3)."""
TO_ROOM2 = ('(move robot room1 hall1)', '(move robot hall1 hall2)',
            '(move_reverse robot hall2 room2)')
ROBOT_OPTIMAL = (*TO_ROOM2, '(pick_up_medkit robot mk1 room2)', '(move robot room2 hall2)',
                 '(move_reverse robot hall2 hall1)', '(move_reverse robot hall1 room1)',
                 '(conduct_triage robot room1)', '(drop_off robot mk1 room1)')
"""The robot's optimal plan ignoring the human: mk1 picked up at step 4, 9 actions."""


@pytest.fixture(scope='module')
def world(tmp_path_factory: pytest.TempPathFactory) -> World:
    out = tmp_path_factory.mktemp('execute') / 'set'
    folders = generate_set(out, per_cell=1, sizes=(2,), observations=(1,))
    return world_of(load_instance(folders[0]), robot_side(robot_dir(out)))


def plan(world: World, *actions: str) -> list[Operator | None]:
    """Operators of the world's task for PDDL actions; None for ``noop``."""
    out: list[Operator | None] = []
    for text in actions:
        if text == 'noop':
            out.append(None)
            continue
        schema, *args = text.strip('()').split()
        op = world.task.operator(schema, tuple(args))
        assert op is not None, text
        out.append(op)
    return out


def test_the_plans_are_valid_alone(world: World) -> None:
    # Each plan alone, beside an idle partner, runs without a failure.
    run = execute(world, 'human', plan(world, *HUMAN_MK2), [])
    assert run.failures == () and run.human_goal is False  # his real goal is elsewhere
    run = execute(world, 'human', [], plan(world, *ROBOT_OPTIMAL))
    assert (run.steps, run.failures, run.conflicts, run.robot_goal) == (9, (), (), True)


def test_a_pick_up_of_a_medkit_the_human_holds_is_a_conflict(world: World) -> None:
    robot = plan(world, 'noop', 'noop', 'noop', *TO_ROOM2, '(pick_up_medkit robot mk1 room2)')
    run = execute(world, 'human', plan(world, *HUMAN_MK1), robot)
    assert run.steps == 7
    assert run.conflicts == (Conflict(7, 'mk1', ('human', 'robot')),)
    assert [(o.action, o.args) for o in run.failures] == [
        ('pick_up_medkit', ('robot', 'mk1', 'room2'))]
    assert world.holder('mk1') == 'human'
    assert run.actual_conflict and not run.robot_goal


def test_both_reaching_for_a_medkit_in_one_step_is_a_conflict(world: World) -> None:
    # Both pick mk1 up at step 5: the human, first by name, gets it; the robot's fails.
    robot = plan(world, 'noop', *TO_ROOM2, '(pick_up_medkit robot mk1 room2)')
    run = execute(world, 'human', plan(world, *HUMAN_MK1), robot)
    assert run.conflicts == (Conflict(5, 'mk1', ('human', 'robot')),)
    step5 = world.history[4]
    assert step5.outcome('human').succeeded and not step5.outcome('robot').succeeded
    assert len(run.failures) == 1 and world.holder('mk1') == 'human'
    assert run.actual_conflict


def test_a_conflict_free_pair_is_not_a_conflict(world: World) -> None:
    run = execute(world, 'human', plan(world, *HUMAN_MK2), plan(world, *ROBOT_OPTIMAL))
    assert run.steps == 9
    assert (run.conflicts, run.gone, run.failures) == ((), (), ())
    assert not run.actual_conflict
    assert run.robot_goal
    assert world.holds(Fact('at', ('mk1', 'room1'))) and world.holds(Fact('at', ('mk2', 'room3')))


def test_a_medkit_found_gone_is_an_actual_conflict(world: World) -> None:
    # The human carries mk1 to hall2 and drops it there (step 7); the robot reaches room2 at
    # step 7 and picks up at step 8: nobody holds mk1 then, but it is no longer in room2.
    human = plan(world, *HUMAN_MK1, '(move human room2 hall2)', '(drop_off human mk1 hall2)')
    robot = plan(world, 'noop', 'noop', 'noop', 'noop', *TO_ROOM2,
                 '(pick_up_medkit robot mk1 room2)')
    run = execute(world, 'human', human, robot)
    assert world.history[7].holders['mk1'] == ''
    assert run.conflicts == ()
    assert len(run.gone) == 1 and run.gone == run.failures
    assert run.gone[0].args == ('robot', 'mk1', 'room2')
    assert [str(u) for u in run.gone[0].unmet] == ['(at mk1 room2)']
    assert run.actual_conflict and not run.robot_goal


def test_waiting_for_a_medkit_that_never_came_is_a_failure_not_a_conflict(world: World) -> None:
    # The robot expects mk1 in room1 (the human never brings it: he uses mk2).
    robot = plan(world, 'noop', 'noop', '(pick_up_medkit robot mk1 room1)',
                 '(conduct_triage robot room1)', '(drop_off robot mk1 room1)')
    run = execute(world, 'human', plan(world, *HUMAN_MK2), robot)
    assert len(run.failures) == 3
    assert [str(u) for u in run.failures[0].unmet] == ['(at mk1 room1)']
    assert run.gone == () and run.conflicts == ()
    assert not run.actual_conflict
    assert not run.robot_goal


@pytest.mark.parametrize('start', [0, 1, 4])
def test_the_robot_starts_after_robot_start_steps(world: World, start: int) -> None:
    robot = plan(world, *ROBOT_OPTIMAL)
    run = execute(world, 'human', plan(world, *HUMAN_MK2), robot, robot_start=start)
    assert run.steps == start + 9 == len(world.history)
    robot_actions = [r.outcome('robot') for r in world.history]
    assert all(o.noop for o in robot_actions[:start])
    assert [(o.action, o.args) for o in robot_actions[start:]] == [
        (op.schema, op.args) for op in robot]
    assert world.history[start].step == start + 1
    assert run.robot_goal and not run.actual_conflict

