"""The shared resource profile type: validation and padding."""

from __future__ import annotations

import math

import pytest
from cohab_core.profile import (
    ProfileError,
    ProfileKind,
    ProfileSet,
    ResourceProfile,
    make_set,
    priority_mean,
)
from cohab_core.task import Fact

AT = Fact('at', ('mk1', 'room1'))


def usage(values, **kw):
    return ResourceProfile('mk1', ProfileKind.USAGE, values, **kw)


@pytest.mark.parametrize('values', [[0.5, math.nan], [1.2], [-0.1], []])
def test_values_must_be_probabilities(values):
    with pytest.raises(ProfileError):
        usage(values)


def test_kind_and_fluent_agree():
    with pytest.raises(ProfileError, match='fluent profile needs a fluent'):
        ResourceProfile('mk1', ProfileKind.FLUENT, [1.0])
    with pytest.raises(ProfileError):
        ResourceProfile('mk1', ProfileKind.USAGE, [1.0], AT)


def test_last_value_persists():
    p = usage([0.0, 1.0, 0.25])
    assert p.at(2) == 0.25 and p.at(40) == 0.25
    assert p.over(4) == (0.0, 1.0, 0.25, 0.25, 0.25)
    with pytest.raises(ProfileError):
        p.at(-1)


def test_set_lengths_and_padding():
    with pytest.raises(ProfileError, match='different lengths'):
        ProfileSet(0, (usage([0.0]), ResourceProfile('mk1', ProfileKind.FLUENT, [0, 1], AT)))
    s = make_set(3, [usage([0.0]), ResourceProfile('mk1', ProfileKind.FLUENT, [0, 1], AT)])
    assert s.length == 2 and s.usage('mk1')[0].values == (0.0, 0.0)
    assert s.fluent(AT)[0].values == (0.0, 1.0) and s.resources() == ['mk1']


def test_duplicate_profiles_rejected():
    with pytest.raises(ProfileError, match='duplicate'):
        ProfileSet(0, (usage([0.0]), usage([1.0])))


def test_priority_mean():
    """Priorities 1.0 and 0.5 weigh 2/3 and 1/3: (1, 0) and (0, 1) give (2/3, 1/3), then 1/3."""
    a = usage([1.0, 0.0], source_agent='commander', priority=1.0)
    b = usage([0.0, 1.0], source_agent='medic', priority=0.5)
    assert priority_mean([a, b], 3) == pytest.approx((2 / 3, 1 / 3, 1 / 3))
    zero = [usage([1.0], priority=0.0), usage([0.0], source_agent='x', priority=0.0)]
    assert priority_mean(zero, 1) == (0.5,)
    assert priority_mean([], 2) == (0.0, 0.0)


def test_rebased_drops_past_steps_and_keeps_the_final_value() -> None:
    usage = ResourceProfile('mk1', ProfileKind.USAGE, (0.0, 0.5, 1.0, 0.25))
    profiles = make_set(3, [usage])
    later = profiles.rebased(5)
    assert later.origin_step == 5 and later.profiles[0].values == (1.0, 0.25)
    assert profiles.rebased(9).profiles[0].values == (0.25,)
    earlier = profiles.rebased(1)
    assert earlier.origin_step == 1
    assert earlier.profiles[0].values == (0.0, 0.0, 0.0, 0.5, 1.0, 0.25)
    assert profiles.rebased(3) is profiles


def test_rebased_is_bounded_by_length_however_far_apart_the_clocks_are() -> None:
    profiles = make_set(4_294_967_295, [ResourceProfile('mk1', ProfileKind.USAGE, (0.5, 1.0))])
    early = profiles.rebased(5, length=13)
    assert early.origin_step == 5 and early.profiles[0].values == (0.5,) * 13
    assert profiles.rebased(4_294_967_296, length=13).profiles[0].values == (1.0,)
