"""``scenario generate building OUT``: write a generated scenario folder.

::

    scenario generate building --rooms N --resources K --humans H [--seed S] OUT

writes OUT/scenario.yaml, domain.pddl, robot.pddl and per human humanI.pddl and
humanI_hyps.dat (:mod:`cohab_core.building`), then prints the scenario file and a summary.
OUT must be missing, empty or a previous building's folder. Bad input: one line on stderr,
exit code 2.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from .building import MAX_HUMANS, MAX_RESOURCES, MAX_ROOMS, BuildingSpec, generate, write
from .errors import CohabError

PROG = 'scenario'


def parser() -> argparse.ArgumentParser:
    """The command line of ``scenario``."""
    p = argparse.ArgumentParser(prog=PROG, description=__doc__.splitlines()[0])
    commands = p.add_subparsers(dest='command', required=True)
    gen = commands.add_parser('generate', help='write a generated scenario folder')
    worlds = gen.add_subparsers(dest='world', required=True)
    building = worlds.add_parser('building', help='corridors and rooms on a grid')
    building.add_argument('--rooms', type=int, required=True, metavar='N',
                          help=f'rooms, 4..{MAX_ROOMS}')
    building.add_argument('--resources', type=int, required=True, metavar='K',
                          help=f'shared resources |Λ| (medkits, tools, doors), 3..{MAX_RESOURCES}')
    building.add_argument('--humans', type=int, default=1, metavar='H',
                          help=f'humans, 1..{MAX_HUMANS} (default 1)')
    building.add_argument('--seed', type=int, default=0, metavar='S')
    building.add_argument('out', metavar='OUT', help='the scenario folder to write')
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``scenario`` executable."""
    args = parser().parse_args(argv)
    try:
        world = generate(BuildingSpec(args.rooms, args.resources, args.humans, args.seed))
        path = write(world, args.out)
    except (CohabError, OSError) as err:
        print(f'{PROG}: error: {err}', file=sys.stderr)
        return 2
    medkits, tools, doors = world.spec.kinds
    print(path)
    print(f'{world.spec.name}: {len(world.locations)} locations ({len(world.halls)} halls, '
          f'{len(world.rooms)} rooms, {len(world.doors)} doorways), {medkits} medkits, '
          f'{tools} tools, {doors} doors, {len(world.humans)} humans, horizon {world.horizon}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
