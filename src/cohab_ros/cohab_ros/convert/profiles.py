"""ResourceProfile and ResourceProfiles <-> ResourceProfile and ProfileSet (section 2.3)."""

from __future__ import annotations

from collections.abc import Collection

from cohab_core.errors import MessageError, ProfileError
from cohab_core.profile import ProfileKind, ProfileSet, ResourceProfile

from cohab_msgs.msg import GroundAtom, ResourceProfiles
from cohab_msgs.msg import ResourceProfile as ProfileMsg

from .goals import fact_from_msg, fact_to_msg
from .names import MAX_PROFILE_STEPS, bounded, fraction, name, optional_name


def profile_to_msg(profile: ResourceProfile) -> ProfileMsg:
    """ResourceProfile -> ResourceProfile message."""
    return ProfileMsg(
        resource=profile.resource, kind=profile.kind.value,
        fluent=fact_to_msg(profile.fluent) if profile.fluent else GroundAtom(),
        probability=list(profile.values), source_agent=profile.source_agent,
        priority=float(profile.priority), zero_conflict=bool(profile.zero_conflict))


def profiles_to_msg(profiles: ProfileSet) -> ResourceProfiles:
    """ProfileSet -> ResourceProfiles (header left for the publisher to stamp)."""
    return ResourceProfiles(origin_step=int(profiles.origin_step),
                            profiles=[profile_to_msg(p) for p in profiles.profiles])


def profile_from_msg(msg: ProfileMsg, where: str = 'ResourceProfile') -> ResourceProfile:
    """ResourceProfile message -> ResourceProfile; MessageError names the bad field."""
    resource = name(msg.resource, 'a resource name', f'{where}.resource',
                    blank='empty resource name')
    source = optional_name(msg.source_agent, 'an agent name', f'{where}.source_agent')
    try:
        kind = ProfileKind(msg.kind)
    except ValueError:
        raise MessageError(f'{where}.kind: {msg.kind} is not USAGE (0) or FLUENT (1)') from None
    fluent = None
    if kind is ProfileKind.FLUENT:
        fluent = fact_from_msg(msg.fluent, f'{where}.fluent')
    elif msg.fluent.predicate or msg.fluent.arguments:
        raise MessageError(f'{where}.fluent: a USAGE profile has no fluent')
    bounded(msg.probability, MAX_PROFILE_STEPS, f'{where}.probability', 'values')
    if not len(msg.probability):
        raise MessageError(f'{where}.probability: no values')
    values = tuple(fraction(float(v), f'{where}.probability[{i}]')
                   for i, v in enumerate(msg.probability))
    priority = fraction(msg.priority, f'{where}.priority')
    try:
        return ResourceProfile(resource, kind, values, fluent, source, priority,
                               bool(msg.zero_conflict))
    except ProfileError as err:
        raise MessageError(f'{where}: {err}') from None


def profiles_from_msg(msg: ResourceProfiles, resources: Collection[str] | None = None,
                      where: str = 'ResourceProfiles') -> ProfileSet:
    """ResourceProfiles -> ProfileSet; all profiles have the same length, none is repeated.

    A repeated profile is one with the resource, kind, fluent and source agent of an earlier
    one. ``resources``, if given, are the declared resources: a profile of another one is an
    error.
    """
    profiles = tuple(profile_from_msg(p, f'{where}.profiles[{i}]')
                     for i, p in enumerate(msg.profiles))
    seen: dict[tuple, int] = {}
    for i, p in enumerate(profiles):
        if len(p.values) != len(profiles[0].values):
            raise MessageError(f'{where}.profiles: lengths differ (profiles[{i}] has '
                               f'{len(p.values)} values, profiles[0] {len(profiles[0].values)}); '
                               'every probability array must cover the same steps')
        first = seen.setdefault((*p.key, p.source_agent), i)
        if first != i:
            raise MessageError(f'{where}.profiles[{i}]: repeats profiles[{first}] (the same '
                               'resource, kind, fluent and source_agent)')
        if resources is not None and p.resource not in resources:
            raise MessageError(f'{where}.profiles[{i}].resource: {p.resource!r} is not a '
                               f'resource of the scenario ({", ".join(sorted(resources))})')
    try:
        return ProfileSet(int(msg.origin_step), profiles)
    except ProfileError as err:
        raise MessageError(f'{where}: {err}') from None
