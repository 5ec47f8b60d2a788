"""When the planner node re-plans: wall clock, lockstep clock, answers (triggers)."""

from cohab_core.profile import ProfileKind, ProfileSet, ResourceProfile
from cohab_planner.triggers import Triggers


def profiles(origin: int) -> ProfileSet:
    return ProfileSet(origin, (ResourceProfile('mk1', ProfileKind.USAGE, (0.5, 0.5)),))


def test_wall_clock_solves_every_update_and_states_that_need_it() -> None:
    triggers = Triggers()
    assert triggers.latest is None
    assert triggers.on_robot_state(0, 'the plan failed') is None  # no profiles yet
    first = profiles(0)
    assert triggers.on_profiles(first) is first and triggers.latest is first
    assert triggers.on_robot_state(1, '') is None  # the plan in effect holds
    assert triggers.on_robot_state(2, 'the plan failed') is first
    assert triggers.on_answers(1) is None and triggers.on_answers(0) is first


def test_lockstep_solves_once_per_step_when_state_and_profiles_agree() -> None:
    lockstep = [True]
    triggers = Triggers(lambda: lockstep[0])
    assert triggers.on_profiles(profiles(1)) is None  # no robot state yet
    at_1 = profiles(1)
    assert triggers.on_profiles(at_1) is None
    assert triggers.on_robot_state(1, '') is at_1  # both at step 1
    assert triggers.on_robot_state(1, 'again') is None  # step 1 was planned
    assert triggers.on_profiles(profiles(1)) is None
    assert triggers.on_robot_state(2, '') is None  # the profiles of step 2 are missing
    at_2 = profiles(2)
    assert triggers.on_profiles(at_2) is at_2
    assert triggers.on_answers(0) is at_2  # every request answered: again
    triggers.clear()
    assert triggers.latest is None and triggers.on_robot_state(2, '') is None
    lockstep[0] = False
    assert triggers.on_profiles(at_2) is at_2
