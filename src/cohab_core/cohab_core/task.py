r"""The ground planning task: atoms, operators and states (section 2.1).

A state is an ``int`` bit set over ``GroundTask.facts``: bit ``i`` set means fact ``i``
holds. Operators carry the same sets both as frozensets of indices (readable) and as bit
masks (fast). The transition function is delta(a, s) = (s \\ eff-(a)) U eff+(a) when every
precondition holds, undefined otherwise (``transition`` applies actions and plans).
"""

from __future__ import annotations

import functools
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

from .errors import BeliefModelError

State = int

_FACT_RE = re.compile(r'^\(\s*([^()\s]+)((?:\s+[^()\s]+)*)\s*\)$')


@dataclass(frozen=True, slots=True, order=True)
class Fact:
    """A ground atom such as ``(at mk1 room2)``."""

    predicate: str
    args: tuple[str, ...] = ()

    def __str__(self) -> str:
        return '(' + ' '.join((self.predicate, *self.args)) + ')'

    @classmethod
    def parse(cls, text: str) -> Fact:
        """Read ``(pred a b)`` (case-insensitive); raise BeliefModelError otherwise."""
        match = _FACT_RE.match(text.strip().lower())
        if not match:
            raise BeliefModelError(f'not a ground atom: {text!r} (expected "(predicate arg ...)")')
        return cls(match.group(1), tuple(match.group(2).split()))


@dataclass(frozen=True, slots=True, order=True)
class Literal:
    """A possibly negated ground atom, as in goals and preconditions."""

    fact: Fact
    positive: bool = True

    def __str__(self) -> str:
        return str(self.fact) if self.positive else f'(not {self.fact})'

    @classmethod
    def parse(cls, text: str) -> Literal:
        """Read ``(pred a)`` or ``(not (pred a))``."""
        body = text.strip().lower()
        match = re.match(r'^\(\s*not\s+(\(.*\))\s*\)$', body)
        if match:
            return cls(Fact.parse(match.group(1)), False)
        return cls(Fact.parse(body), True)


Goal = tuple[Literal, ...]
"""A conjunction of literals (a member of the hypothesis goal set)."""


def goal_name(goal: Goal) -> str:
    """Canonical text of a goal, e.g. ``(conducted_triage c room1) & (not (has_medkit c))``."""
    return ' & '.join(str(lit) for lit in goal)


def parse_goal(text: str) -> Goal:
    """Read comma-separated literals (the public goal-recognition benchmark's hyps format)."""
    parts = [p for p in split_top_level(text) if p.strip()]
    if not parts:
        raise BeliefModelError(f'empty goal: {text!r}')
    return tuple(Literal.parse(p) for p in parts)


def split_top_level(text: str, separators: str = ',') -> list[str]:
    """Split ``text`` at each of ``separators`` outside parentheses (the parts unstripped)."""
    parts, depth, start = [], 0, 0
    for i, ch in enumerate(text):
        if ch == '(':
            depth += 1
        elif ch == ')':
            depth -= 1
        elif ch in separators and depth == 0:
            parts.append(text[start:i])
            start = i + 1
    parts.append(text[start:])
    return parts


def bits(indices: Iterable[int]) -> int:
    """Bit set of the given fact indices."""
    mask = 0
    for i in indices:
        mask |= 1 << i
    return mask


def union(masks: Iterable[int]) -> int:
    """The bit set holding every bit of ``masks``."""
    out = 0
    for mask in masks:
        out |= mask
    return out


def indices(mask: int) -> list[int]:
    """Fact indices set in a bit set, ascending."""
    out = []
    while mask:
        low = mask & -mask
        out.append(low.bit_length() - 1)
        mask ^= low
    return out


@dataclass(frozen=True, slots=True)
class Operator:
    """A ground action a = <N, C, P, E> with positive and negative preconditions.

    ``variant`` numbers the definitions of an action name defined several times with
    different bodies (0: the first): the variants share ``schema`` and ``label``, since an
    observer sees only the name, but are distinct operators.
    """

    schema: str
    args: tuple[str, ...]
    cost: int
    pre: frozenset[int]
    pre_neg: frozenset[int]
    add: frozenset[int]
    delete: frozenset[int]
    pre_mask: int = field(default=0, compare=False)
    neg_mask: int = field(default=0, compare=False)
    add_mask: int = field(default=0, compare=False)
    del_mask: int = field(default=0, compare=False)
    variant: int = 0

    @classmethod
    def make(cls, schema: str, args: Sequence[str], cost: int, pre: Iterable[int],
             pre_neg: Iterable[int], add: Iterable[int], delete: Iterable[int],
             variant: int = 0) -> Operator:
        """Build an operator and its masks; an atom both added and deleted is added."""
        pre, pre_neg, add = frozenset(pre), frozenset(pre_neg), frozenset(add)
        delete = frozenset(delete) - add
        return cls(schema, tuple(args), int(cost), pre, pre_neg, add, delete,
                   bits(pre), bits(pre_neg), bits(add), bits(delete), int(variant))

    @property
    def label(self) -> str:
        """PDDL form, e.g. ``(move robot room1 hall1)``."""
        return '(' + ' '.join((self.schema, *self.args)) + ')'

    @property
    def listing_name(self) -> str:
        """The paper's listing form, e.g. ``MOVE_ROBOT_ROOM1_HALL1``."""
        return '_'.join((self.schema, *self.args)).upper()

    def applicable(self, state: State) -> bool:
        """All positive preconditions hold and no negative one does."""
        return state & self.pre_mask == self.pre_mask and not state & self.neg_mask

    def apply(self, state: State) -> State:
        """delta(a, s) for an applicable operator."""
        return (state & ~self.del_mask) | self.add_mask


@dataclass(frozen=True)
class GroundTask:
    """A reachability-pruned STRIPS task <F, O, I, G> with static facts removed."""

    facts: tuple[Fact, ...]
    operators: tuple[Operator, ...]
    init: State
    goal: Goal
    objects: dict[str, str]
    static: frozenset[Fact] = frozenset()
    name: str = ''
    index: dict[Fact, int] = field(init=False, repr=False, compare=False)
    by_label: dict[tuple[str, tuple[str, ...]], tuple[Operator, ...]] = field(
        init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, 'index', {f: i for i, f in enumerate(self.facts)})
        by_label: dict[tuple[str, tuple[str, ...]], list[Operator]] = {}
        for op in sorted(self.operators, key=lambda o: o.variant):
            by_label.setdefault((op.schema, op.args), []).append(op)
        object.__setattr__(self, 'by_label', {k: tuple(v) for k, v in by_label.items()})

    # -- states -----------------------------------------------------------------------
    def state_of(self, facts: Iterable[Fact]) -> State:
        """Bit set of the given fluent facts; static or unknown facts are an error."""
        mask = 0
        for fact in facts:
            i = self.index.get(fact)
            if i is None:
                raise BeliefModelError(f'{fact} is not a fluent of task {self.name!r}')
            mask |= 1 << i
        return mask

    def facts_of(self, state: State) -> list[Fact]:
        """Facts true in a state, in index order."""
        return [self.facts[i] for i in indices(state)]

    def holds(self, literal: Literal, state: State) -> bool:
        """Truth of a literal in a state; static facts are taken from ``static``."""
        i = self.index.get(literal.fact)
        true = literal.fact in self.static if i is None else bool(state >> i & 1)
        return true == literal.positive

    def satisfies(self, goal: Goal, state: State) -> bool:
        """Whether a state satisfies a conjunction of literals."""
        return all(self.holds(lit, state) for lit in goal)

    def goal_masks(self, goal: Goal | None = None) -> tuple[int, int] | None:
        """(positive mask, negative mask) of a goal, or None if statics make it impossible."""
        pos = neg = 0
        for lit in self.goal if goal is None else goal:
            i = self.index.get(lit.fact)
            if i is None:
                # Static or unreachable: its truth never changes.
                if (lit.fact in self.static) != lit.positive:
                    return None
                continue
            if lit.positive:
                pos |= 1 << i
            else:
                neg |= 1 << i
        if pos & neg:
            return None
        return pos, neg

    def with_goal(self, goal: Goal) -> GroundTask:
        """The same task with another goal (operators are goal-independent)."""
        return self._copy(goal=tuple(goal))

    def with_init(self, state: State) -> GroundTask:
        """The same task from another initial state."""
        return self._copy(init=state)

    def _copy(self, **changes: object) -> GroundTask:
        # Shares the (immutable) indexes instead of rebuilding them in __post_init__.
        clone = object.__new__(GroundTask)
        for name in ('facts', 'operators', 'init', 'goal', 'objects', 'static', 'name',
                     'index', 'by_label'):
            object.__setattr__(clone, name, changes.get(name, getattr(self, name)))
        return clone

    def variants(self, schema: str, args: Sequence[str]) -> tuple[Operator, ...]:
        """The reachable ground operators of this name and arguments (several: variants)."""
        return self.by_label.get((schema.lower(), tuple(a.lower() for a in args)), ())

    def operator(self, schema: str, args: Sequence[str],
                 state: State | None = None) -> Operator | None:
        """The ground operator with this schema and arguments, if reachable.

        Of several variants the first, or with ``state`` the first applicable there (the
        first if none is).
        """
        found = self.variants(schema, args)
        if state is not None:
            for op in found:
                if op.applicable(state):
                    return op
        return found[0] if found else None


@functools.lru_cache(maxsize=4096)
def parse_pattern(text: str) -> Fact:
    """Read an atom pattern such as ``(at mk1 ?l)``: ``?``-arguments match anything.

    Memoised (a Fact is immutable): ``ResourceSpec`` parses its patterns on every query.
    """
    return Fact.parse(text)


def matches(pattern: Fact, fact: Fact) -> bool:
    """Whether a ground fact instantiates an atom pattern."""
    return (pattern.predicate == fact.predicate and len(pattern.args) == len(fact.args)
            and all(p.startswith('?') or p == a for p, a in zip(pattern.args, fact.args,
                                                                 strict=True)))
