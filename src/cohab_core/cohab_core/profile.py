"""Resource profiles (section 2.3), the one core type shared by recognition and planner.

A profile maps plan steps to [0, 1]. ``values[i]`` is the value at step ``origin + i``;
step 0 of a profile set is its origin, "now", the step of the latest observation. Past
the end a profile keeps its last value (the human stays in the final state of the
predicted plans).

Step convention (how an effect of the human becomes visible to the robot): the human's
step t is the execution of its t-th action from the origin, between its states s_{t-1}
and s_t. A *usage* profile G^lambda(t) is the probability that lambda is in use at some
moment of step t (held in s_{t-1} or in s_t); a *fluent* profile G^{f^lambda}(t) is the
probability that f holds throughout step t (in s_{t-1} and in s_t); for t = 0 both read
s_0. The robot's demand h_{f,t} for its action at step t+1 is read against G^{f}(t), so
a fluent the human makes true at step t can be used by the robot from step t+2.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from enum import Enum

from .errors import ProfileError
from .task import Fact


class ProfileKind(Enum):
    """Usage of a resource, or a fluent the resource influences."""

    USAGE = 0
    FLUENT = 1


@dataclass(frozen=True, slots=True)
class ResourceProfile:
    """G^lambda (usage) or G^{f^lambda} (fluent) for one resource, from one source."""

    resource: str
    kind: ProfileKind
    values: tuple[float, ...]
    fluent: Fact | None = None
    source_agent: str = ''
    priority: float = 1.0
    zero_conflict: bool = False

    def __post_init__(self) -> None:
        values = self.values
        if type(values) is not tuple or not all(type(v) is float for v in values):
            values = tuple(map(float, values))
            object.__setattr__(self, 'values', values)
        if not self.resource:
            raise ProfileError('profile without a resource name')
        if not values:
            raise ProfileError(f'{self._where()}: no values')
        if not (0.0 <= min(values) and max(values) <= 1.0) or math.isnan(math.fsum(values)):
            for i, v in enumerate(values):
                if math.isnan(v) or not 0.0 <= v <= 1.0:
                    raise ProfileError(f'{self._where()}: value {v!r} at step {i} is not in '
                                       '[0, 1]')
        if (self.kind is ProfileKind.FLUENT) != (self.fluent is not None):
            raise ProfileError(f'{self._where()}: a fluent profile needs a fluent, a usage '
                               'profile none')
        if math.isnan(self.priority) or not 0.0 <= self.priority <= 1.0:
            raise ProfileError(f'{self._where()}: priority {self.priority!r} is not in [0, 1]')

    def _where(self) -> str:
        return f'profile of {self.resource!r}' + (f' fluent {self.fluent}' if self.fluent
                                                  else '')

    def at(self, t: int) -> float:
        """Value at step t >= 0 (relative to the origin); the last value past the end."""
        if t < 0:
            raise ProfileError(f'step {t} is before the origin')
        return self.values[t] if t < len(self.values) else self.values[-1]

    def over(self, horizon: int) -> tuple[float, ...]:
        """Values at steps 0..horizon."""
        return tuple(self.at(t) for t in range(horizon + 1))

    @property
    def key(self) -> tuple[str, ProfileKind, Fact | None]:
        """Identity of what this profile describes (resource, kind, fluent)."""
        return self.resource, self.kind, self.fluent


@dataclass(frozen=True)
class ProfileSet:
    """All profiles published at one origin step, validated for consistent lengths."""

    origin_step: int
    profiles: tuple[ResourceProfile, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, 'profiles', tuple(self.profiles))
        if self.origin_step < 0:
            raise ProfileError(f'origin step {self.origin_step} < 0')
        lengths = {len(p.values) for p in self.profiles}
        if len(lengths) > 1:
            raise ProfileError(f'profiles of one set have different lengths {sorted(lengths)}')
        seen = set()
        for p in self.profiles:
            key = (*p.key, p.source_agent)
            if key in seen:
                raise ProfileError(f'duplicate profile {p.resource!r} {p.kind.name} '
                                   f'{p.fluent or ""} from {p.source_agent!r}')
            seen.add(key)

    @property
    def length(self) -> int:
        """Number of steps each profile covers (0 for an empty set)."""
        return len(self.profiles[0].values) if self.profiles else 0

    def usage(self, resource: str) -> list[ResourceProfile]:
        """Usage profiles of a resource (one per source agent)."""
        return [p for p in self.profiles
                if p.kind is ProfileKind.USAGE and p.resource == resource]

    def fluent(self, fact: Fact) -> list[ResourceProfile]:
        """Fluent profiles of a ground fluent (one per source agent)."""
        return [p for p in self.profiles if p.kind is ProfileKind.FLUENT and p.fluent == fact]

    def resources(self) -> list[str]:
        """Resources with at least one profile, sorted."""
        return sorted({p.resource for p in self.profiles})

    def rebased(self, step: int, length: int | None = None) -> ProfileSet:
        """The same profiles on the shared clock from absolute ``step`` on (the robot's now).

        Index 0 of the result is absolute step ``step``. Profiles computed at an earlier
        origin lose their first ``step - origin_step`` values (those steps are past; past the
        end the last value persists). A step before the origin (the robot's clock behind
        the latest observation) repeats the origin's value: nothing is known of the past.
        ``length`` (e.g. the planner's T + 1) bounds the result, however far apart the two
        clocks are.
        """
        if step < 0:
            raise ProfileError(f'step {step} < 0')
        if step == self.origin_step and length is None:
            return self
        skip = step - self.origin_step
        full = max(self.length - skip, 1)
        size = full if length is None else max(1, min(full, length))
        return ProfileSet(step, tuple(
            dataclasses.replace(p, values=tuple(p.at(max(skip + i, 0)) for i in range(size)))
            for p in self.profiles))


def pad(values: Sequence[float], length: int) -> tuple[float, ...]:
    """Extend values to ``length`` with the last value (the final state persists)."""
    values = tuple(values)
    if not values:
        raise ProfileError('cannot pad an empty profile')
    return values + (values[-1],) * max(0, length - len(values))


def priority_mean(sources: Sequence[ResourceProfile], steps: int) -> tuple[float, ...]:
    """Σ_i w_i G_i(t) for t = 0..steps-1, w_i = priority_i / Σ_j priority_j (section 2.3).

    The weights are the normalised priorities of the sources given (equal weights if they
    are all 0); no source gives zeros. The one weighting rule of several humans' profiles,
    shared by the planner and ``cohab_recognition.profiles.combine``.
    """
    if not sources:
        return (0.0,) * steps
    if len(sources) == 1:  # weight 1: the source's own values (what the sum below gives)
        return tuple(min(1.0, sources[0].at(t)) for t in range(steps))
    total = math.fsum(p.priority for p in sources)
    weights = ([p.priority / total for p in sources] if total > 0
               else [1.0 / len(sources)] * len(sources))
    return tuple(min(1.0, math.fsum(w * p.at(t) for w, p in zip(weights, sources, strict=True)))
                 for t in range(steps))


def make_set(origin_step: int, profiles: Iterable[ResourceProfile]) -> ProfileSet:
    """A ProfileSet whose profiles are padded to the longest one."""
    profiles = list(profiles)
    length = max((len(p.values) for p in profiles), default=0)
    return ProfileSet(origin_step, tuple(
        ResourceProfile(p.resource, p.kind, pad(p.values, length), p.fluent, p.source_agent,
                        p.priority, p.zero_conflict) for p in profiles))
