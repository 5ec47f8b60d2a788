"""cohab_msgs: every interface imports, round-trips through CDR, and documents every field."""

import importlib
import re
from pathlib import Path

import pytest
from rclpy.serialization import deserialize_message, serialize_message

PKG_DIR = Path(__file__).resolve().parents[1] / 'src' / 'cohab_msgs'
MSG_FILES = sorted((PKG_DIR / 'msg').glob('*.msg'))
SRV_FILES = sorted((PKG_DIR / 'srv').glob('*.srv'))
ACTION_FILES = sorted((PKG_DIR / 'action').glob('*.action'))
INTERFACES = MSG_FILES + SRV_FILES + ACTION_FILES
FIELD = re.compile(r'^[A-Za-z][\w/]*(<=\d+)?(\[\d*\]|\[<=\d+\])?\s+[A-Za-z]\w*')


def cmake_interfaces() -> list[str]:
    """Return the interface files listed in rosidl_generate_interfaces of CMakeLists.txt."""
    text = (PKG_DIR / 'CMakeLists.txt').read_text()
    return re.findall(r'"((?:msg|srv|action)/\w+\.(?:msg|srv|action))"', text)


def test_every_interface_file_is_generated() -> None:
    """Every .msg/.srv/.action file is listed in rosidl_generate_interfaces, nothing else."""
    listed = sorted(cmake_interfaces())
    on_disk = sorted(str(p.relative_to(PKG_DIR)) for p in INTERFACES)
    assert listed == on_disk


@pytest.mark.parametrize('path', INTERFACES, ids=lambda p: p.name)
def test_interface_imports(path: Path) -> None:
    """Each interface imports from the built package and constructs."""
    module = importlib.import_module(f'cohab_msgs.{path.suffix[1:]}')
    cls = getattr(module, path.stem)
    if path.suffix == '.srv':
        cls.Request()
        cls.Response()
    elif path.suffix == '.action':
        cls.Goal()
        cls.Result()
        cls.Feedback()
    else:
        cls()


@pytest.mark.parametrize('path', INTERFACES, ids=lambda p: p.name)
def test_every_field_has_a_comment(path: Path) -> None:
    """Each field and constant line carries a comment (meaning, units: plan steps)."""
    undocumented = []
    for number, line in enumerate(path.read_text().splitlines(), start=1):
        code, _, comment = line.partition('#')
        code = code.strip()
        if not code or code == '---':
            continue
        assert FIELD.match(code), f'{path.name}:{number}: not a field or constant: {line!r}'
        if not comment.strip():
            undocumented.append(f'{path.name}:{number}: {code}')
    assert not undocumented, 'fields without a comment:\n' + '\n'.join(undocumented)


def test_comment_check_catches_a_bare_field(tmp_path: Path) -> None:
    """The comment check fails on a field without a comment."""
    bare = tmp_path / 'Bare.msg'
    bare.write_text('# header comment\nstring name  # ok\nuint32 step\n')
    with pytest.raises(AssertionError, match='Bare.msg:3: uint32 step'):
        test_every_field_has_a_comment(bare)


def test_resource_profiles_round_trip() -> None:
    """ResourceProfiles survives serialize_message / deserialize_message."""
    from cohab_msgs.msg import GroundAtom, ResourceProfile, ResourceProfiles

    msg = ResourceProfiles(origin_step=3)
    msg.header.frame_id = 'usar'
    msg.header.stamp.sec = 12
    msg.profiles = [
        ResourceProfile(resource='mk1', kind=ResourceProfile.USAGE,
                        probability=[0.0, 0.25, 1.0, 1.0], source_agent='commander',
                        priority=0.5, zero_conflict=False),
        ResourceProfile(resource='mk1', kind=ResourceProfile.FLUENT,
                        fluent=GroundAtom(predicate='at', arguments=['mk1', 'room1']),
                        probability=[0.0, 0.0, 0.75], source_agent='commander',
                        priority=1.0, zero_conflict=True),
    ]
    back = deserialize_message(serialize_message(msg), ResourceProfiles)
    assert back == msg
    assert list(back.profiles[0].probability) == [0.0, 0.25, 1.0, 1.0]
    assert back.profiles[1].fluent.arguments == ['mk1', 'room1']
    assert (ResourceProfile.USAGE, ResourceProfile.FLUENT) == (0, 1)


def test_robot_plan_round_trip() -> None:
    """RobotPlan survives serialize_message / deserialize_message."""
    from cohab_msgs.msg import ObjectiveTerm, PlanStep, RobotPlan

    msg = RobotPlan(
        steps=[PlanStep(index=1, action='move', arguments=['robot', 'room1', 'hall1'],
                        name='MOVE_ROBOT_ROOM1_HALL1', cost=1.0),
               PlanStep(index=2, action='noop', name='NOOP', cost=0.0)],
        total_cost=1.0, objective=1.5,
        terms=[ObjectiveTerm(name='cost', value=1.0), ObjectiveTerm(name='conflict', value=0.5)],
        status='OPTIMAL', reason='', solve_time=0.02, horizon=2, behaviour='compromise',
        origin_step=4, encoding='cpsat')
    back = deserialize_message(serialize_message(msg), RobotPlan)
    assert back == msg
    assert [s.name for s in back.steps] == ['MOVE_ROBOT_ROOM1_HALL1', 'NOOP']


def test_predicted_plans_round_trip() -> None:
    """PredictedPlans survives serialize_message / deserialize_message."""
    from cohab_msgs.msg import (
        AgentAction,
        Goal,
        GoalLiteral,
        GroundAtom,
        PredictedPlan,
        PredictedPlans,
    )

    goal = Goal(name='(conducted_triage commander room1)', probability=0.75, literals=[
        GoalLiteral(atom=GroundAtom(predicate='conducted_triage',
                                    arguments=['commander', 'room1']), negated=False)])
    msg = PredictedPlans(agent='commander', origin_step=2, plans=[
        PredictedPlan(goal=goal, weight=0.75, length=3, steps=[
            AgentAction(agent='commander', action='move', arguments=['commander', 'a', 'b'],
                        step=3),
            AgentAction(agent='commander', action='move', arguments=['commander', 'b', 'c'],
                        step=4)])])
    msg.header.stamp.sec = 7
    back = deserialize_message(serialize_message(msg), PredictedPlans)
    assert back == msg
    assert [s.step for s in back.plans[0].steps] == [3, 4]
    assert back.plans[0].goal.literals[0].atom.arguments == ['commander', 'room1']


def test_service_round_trip() -> None:
    """A PlanRequest response survives serialization."""
    from cohab_msgs.srv import PlanRequest

    response = PlanRequest.Response(success=False, message='infeasible')
    response.plan.status = 'INFEASIBLE'
    response.plan.reason = 'goal unreachable within 2 steps'
    back = deserialize_message(serialize_message(response), PlanRequest.Response)
    assert back == response


def test_plan_step_action_round_trip() -> None:
    """ExecutePlanStep's goal and result survive serialization; the result's clock is unset."""
    from cohab_msgs.action import ExecutePlanStep
    from cohab_msgs.msg import GroundAtom

    goal = ExecutePlanStep.Goal(agent='robot', action='move',
                                arguments=['robot', 'room1', 'hall1'], step=4)
    assert deserialize_message(serialize_message(goal), ExecutePlanStep.Goal) == goal
    result = ExecutePlanStep.Result(success=False, reason='unmet (at mk1 room2)',
                                    absent=[GroundAtom(predicate='at',
                                                       arguments=['mk1', 'room2'])])
    assert result.clock_step == -1 and not result.complete
    assert deserialize_message(serialize_message(result), ExecutePlanStep.Result) == result
