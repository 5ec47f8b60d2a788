"""Write a goal-recognition development suite in the public benchmark format.

Two domains, each a few worlds of growing size, with Ψ and several real goals per world:

- ``grid``: a robot on a W×H grid of places with locked places that open with a key of the
  lock's shape (after the IPC Grid domain of easy-ipc-grid); a goal puts one or two keys
  on given places;
- ``blocks``: the four-operator blocks world; a goal is a tower spelling a "word" of 3-5
  blocks, top clear and bottom on the table (after block-words).

For each real goal one optimal plan is computed (``fd``, or the internal A* without Fast
Downward) and θ is a random subsequence of it with round(L % × its length) actions (at
least one) for each observability level L, as Ramirez & Geffner sample theirs. Folders:
``OUT/<domain>/<L>/<domain>_p<NN>_hyp-<h>_<L>_<s>/`` with domain.pddl, template.pddl,
hyps.dat, obs.dat and real_hyp.dat (``cohab_recognition.benchmark``).

    ./cohab python scripts/make_suite.py OUT [--seed 2010] [--worlds 4] [--psi 8] [--reals 2]
                                             [--samples 1] [--levels 10,30,50,70,100]
                                             [--domains grid,blocks]
"""

from __future__ import annotations

import argparse
import random
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from cohab_core.errors import BeliefModelError, RecognitionError
from cohab_core.search import ObservationMode, SearchLimits, astar
from cohab_core.task import Fact, Goal, Literal
from cohab_recognition.benchmark import PLACEHOLDER, load_instance, write_instance
from cohab_recognition.fd import available, fd_search

GRID_DOMAIN = """(define (domain grid)
  (:requirements :strips :typing)
  (:types place key shape)
  (:predicates (conn ?x ?y - place) (key-shape ?k - key ?s - shape)
               (lock-shape ?x - place ?s - shape) (at ?k - key ?x - place)
               (at-robot ?x - place) (locked ?x - place) (holding ?k - key)
               (open ?x - place) (arm-empty))
  (:action unlock
    :parameters (?curpos ?lockpos - place ?key - key ?shape - shape)
    :precondition (and (conn ?curpos ?lockpos) (key-shape ?key ?shape)
                       (lock-shape ?lockpos ?shape) (at-robot ?curpos) (locked ?lockpos)
                       (holding ?key))
    :effect (and (open ?lockpos) (not (locked ?lockpos))))
  (:action move
    :parameters (?curpos ?nextpos - place)
    :precondition (and (at-robot ?curpos) (conn ?curpos ?nextpos) (open ?nextpos))
    :effect (and (at-robot ?nextpos) (not (at-robot ?curpos))))
  (:action pickup
    :parameters (?curpos - place ?key - key)
    :precondition (and (at-robot ?curpos) (at ?key ?curpos) (arm-empty))
    :effect (and (holding ?key) (not (at ?key ?curpos)) (not (arm-empty))))
  (:action putdown
    :parameters (?curpos - place ?key - key)
    :precondition (and (at-robot ?curpos) (holding ?key))
    :effect (and (arm-empty) (at ?key ?curpos) (not (holding ?key)))))
"""

BLOCKS_DOMAIN = """(define (domain blocks)
  (:requirements :strips :typing)
  (:types block)
  (:predicates (on ?x - block ?y - block) (ontable ?x - block) (clear ?x - block)
               (handempty) (holding ?x - block))
  (:action pick-up
    :parameters (?x - block)
    :precondition (and (clear ?x) (ontable ?x) (handempty))
    :effect (and (not (ontable ?x)) (not (clear ?x)) (not (handempty)) (holding ?x)))
  (:action put-down
    :parameters (?x - block)
    :precondition (holding ?x)
    :effect (and (not (holding ?x)) (clear ?x) (handempty) (ontable ?x)))
  (:action stack
    :parameters (?x - block ?y - block)
    :precondition (and (holding ?x) (clear ?y))
    :effect (and (not (holding ?x)) (not (clear ?y)) (clear ?x) (handempty) (on ?x ?y)))
  (:action unstack
    :parameters (?x - block ?y - block)
    :precondition (and (on ?x ?y) (clear ?x) (handempty))
    :effect (and (holding ?x) (clear ?y) (not (clear ?x)) (not (handempty))
                 (not (on ?x ?y)))))
"""


@dataclass(frozen=True)
class World:
    """One problem of a domain: its template and candidate goals."""

    domain: str
    domain_text: str
    template: str
    goals: tuple[Goal, ...]


def _lit(*words: str) -> Literal:
    return Literal(Fact(words[0], tuple(words[1:])))


def _template(name: str, domain: str, objects: list[str], init: list[str]) -> str:
    return (f'(define (problem {name})\n  (:domain {domain})\n  (:objects\n    '
            + '\n    '.join(objects) + '\n  )\n  (:init\n    ' + '\n    '.join(init)
            + f'\n  )\n  (:goal (and {PLACEHOLDER}))\n)\n')


def grid_world(size: int, rng: random.Random) -> World:
    """A size×size grid, size // 2 locks of two shapes, 2 + size // 6 keys (module docstring)."""
    cells = [(x, y) for x in range(size) for y in range(size)]
    name = {c: f'p{c[0]}-{c[1]}' for c in cells}
    shapes = ['circle', 'square']
    locks = dict(zip(rng.sample(cells, size // 2), (shapes[i % 2] for i in range(size)),
                     strict=False))
    free = [c for c in cells if c not in locks]
    start = rng.choice(free)
    keys = {f'k{i}': (shapes[i % 2], rng.choice(free)) for i in range(2 + size // 6)}
    init = [f'(at-robot {name[start]})', '(arm-empty)']
    for (x, y) in cells:
        for nx, ny in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)):
            if (nx, ny) in name:
                init.append(f'(conn {name[(x, y)]} {name[(nx, ny)]})')
        if (x, y) in locks:
            init += [f'(locked {name[(x, y)]})', f'(lock-shape {name[(x, y)]} {locks[(x, y)]})']
        else:
            init.append(f'(open {name[(x, y)]})')
    for key, (shape, at) in keys.items():
        init += [f'(key-shape {key} {shape})', f'(at {key} {name[at]})']
    objects = [' '.join(name[c] for c in cells) + ' - place', ' '.join(keys) + ' - key',
               ' '.join(shapes) + ' - shape']
    goals = set()
    while len(goals) < 4 * size:
        chosen = rng.sample(sorted(keys), rng.choice((1, 2)))
        goals.add(tuple(_lit('at', k, name[rng.choice(cells)]) for k in chosen))
    return World('grid', GRID_DOMAIN, _template(f'grid-{size}', 'grid', objects, init),
                 tuple(sorted(goals)))


def blocks_world(count: int, rng: random.Random) -> World:
    """``count`` blocks in random towers; goals: random words of 3-5 of them as towers."""
    blocks = [chr(ord('a') + i) for i in range(count)]
    order = rng.sample(blocks, count)
    init = ['(handempty)']
    i = 0
    while i < count:
        height = rng.randint(1, 3)
        tower = order[i:i + height]
        init.append(f'(ontable {tower[0]})')
        init += [f'(on {top} {below})' for below, top in zip(tower, tower[1:], strict=False)]
        init.append(f'(clear {tower[-1]})')
        i += height
    goals = set()
    while len(goals) < 4 * count:
        word = rng.sample(blocks, rng.randint(3, min(5, count)))
        lits = [_lit('clear', word[0])]
        lits += [_lit('on', top, below) for top, below in zip(word, word[1:], strict=False)]
        lits.append(_lit('ontable', word[-1]))
        goals.add(tuple(lits))
    return World('blocks', BLOCKS_DOMAIN,
                 _template(f'blocks-{count}', 'blocks', [' '.join(blocks) + ' - block'], init),
                 tuple(sorted(goals)))


WORLDS: dict[str, Callable[[int, random.Random], World]] = {'grid': grid_world,
                                                             'blocks': blocks_world}
SIZES = {'grid': (4, 5, 6, 7, 8, 9), 'blocks': (5, 6, 7, 8, 9, 10)}
"""The world sizes of each domain: grid side, number of blocks."""
LIMITS = SearchLimits(max_seconds=60.0)


def optimal_plan(task: object, goal: Goal) -> tuple | None:
    """One optimal plan (None: unsolvable or not found within LIMITS)."""
    if available():
        found = fd_search(task, goal, (), ObservationMode.ANY, limits=LIMITS)
    else:
        found = astar(task, goal, limits=LIMITS)
    return found.plans[0] if found.solved else None


def make_world(out: Path, world: World, number: int, args: argparse.Namespace,
               rng: random.Random) -> list[Path]:
    """The instances of one world: Ψ, ``args.reals`` real goals, every level and sample."""
    scratch = write_instance(out / '.scratch', world.domain_text, world.template,
                             world.goals, [], None)
    task = load_instance(scratch).task
    plans = {}
    for goal in rng.sample(list(world.goals), len(world.goals)):
        plan = optimal_plan(task, goal)
        if plan:
            plans[goal] = plan
        if len(plans) == args.psi:
            break
    goals = tuple(plans)
    written = []
    for h, real in enumerate(rng.sample(goals, min(args.reals, len(goals)))):
        plan = plans[real]
        for level in args.levels:
            for s in range(args.samples):
                k = max(1, round(level / 100 * len(plan)))
                picked = sorted(rng.sample(range(len(plan)), k))
                folder = (out / world.domain / str(level)
                          / f'{world.domain}_p{number:02d}_hyp-{h}_{level}_{s}')
                written.append(write_instance(folder, world.domain_text, world.template,
                                              goals, [plan[i].label for i in picked], real))
    for name in ('domain.pddl', 'template.pddl', 'hyps.dat', 'obs.dat'):
        (scratch / name).unlink()
    scratch.rmdir()
    return written


def main(argv: list[str] | None = None) -> int:
    """Write the suite; print one line per world."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('out', type=Path)
    parser.add_argument('--seed', type=int, default=2010)
    parser.add_argument('--worlds', type=int, default=4, help='worlds per domain (1..6)')
    parser.add_argument('--psi', type=int, default=8, help='|Ψ| (2..20)')
    parser.add_argument('--reals', type=int, default=2, help='real goals per world (1..5)')
    parser.add_argument('--samples', type=int, default=1, help='θ per level (1..5)')
    parser.add_argument('--levels', default='10,30,50,70,100')
    parser.add_argument('--domains', default='grid,blocks')
    args = parser.parse_args(argv)
    try:
        args.levels = [int(v) for v in args.levels.split(',')]
    except ValueError:
        parser.error(f'--levels: expected comma-separated integers, got {args.levels!r}')
    domains = args.domains.split(',')
    for what, value, low, high in (('--worlds', args.worlds, 1, 6), ('--psi', args.psi, 2, 20),
                                   ('--reals', args.reals, 1, 5),
                                   ('--samples', args.samples, 1, 5)):
        if not low <= value <= high:
            parser.error(f'{what} must be in {low}..{high}, got {value}')
    if not all(1 <= v <= 100 for v in args.levels):
        parser.error('--levels must be percentages in 1..100')
    if not set(domains) <= set(WORLDS):
        parser.error(f'--domains: known are {", ".join(WORLDS)}')
    rng = random.Random(args.seed)
    try:
        for domain in domains:
            for number, size in enumerate(SIZES[domain][:args.worlds], start=1):
                made = make_world(args.out, WORLDS[domain](size, rng), number, args, rng)
                print(f'{domain} world {number} (size {size}): {len(made)} instances')
    except (RecognitionError, BeliefModelError, OSError) as err:
        print(f'make_suite: {err}', file=sys.stderr)
        return 2
    return 0


if __name__ == '__main__':
    sys.exit(main())
