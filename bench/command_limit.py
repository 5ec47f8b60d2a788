#!/usr/bin/env python3
"""Whole-command time limits: ``plan`` and ``recognize`` against ``--time-limit S``.

    ./cohab python bench/command_limit.py [--rooms 200 --resources 10 --humans 3]
        [--limits 2 10 30] [--observations 3103 310000]

Generates a building (``scenario generate building``, seed 0) and runs ``./cohab plan`` on it
with each limit; writes copies of a shipped USAR instance whose obs.dat holds the given
numbers of observations (random repeats of its own five) and runs ``./cohab recognize`` on
them with each limit. Per run: the wall time, the *start-up* (from the process's start to
its first recognition stage on stderr: Python, reading and grounding, which no limit
interrupts; all of a run that fails while loading) and (wall − start-up) / (1.2 S): the
target is a ratio <= 1.
"""

from __future__ import annotations

import argparse
import random
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
COHAB = str(ROOT / 'cohab')
INSTANCE = ROOT / 'src' / 'cohab_scenarios' / 'scenarios' / 'usar_gr' / 'p10_psi11_obs5'
STAGE = re.compile(r'recognising ')


def timed(argv: list[str]) -> tuple[float, float, int, str]:
    """(wall seconds, start-up seconds, exit code, last stdout/stderr line).

    The start-up is the time from the process's start to its first recognition stage on
    stderr (the whole run if it ends before one: it failed while loading).
    """
    start = time.perf_counter()
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    startup, err = None, []
    for line in proc.stderr:  # type: ignore[union-attr]
        err.append(line)
        if startup is None and STAGE.search(line):
            startup = time.perf_counter() - start
    out = proc.stdout.read()  # type: ignore[union-attr]
    code = proc.wait()
    wall = time.perf_counter() - start
    lines = (out.strip() or ''.join(err).strip()).splitlines()
    return wall, wall if startup is None else startup, code, lines[-1][:70] if lines else ''


def row(what: str, limit: float, wall: float, startup: float, code: int, last: str) -> str:
    """One line of the table: the ratio is (wall − start-up) / (1.2 S)."""
    ratio = (wall - startup) / (1.2 * limit)
    return f'{what:<34} {limit:>6g} {wall:8.2f} {startup:7.2f} {ratio:6.2f} {code:>4}  {last}'


def main(argv: list[str]) -> int:
    """Run every case; one line each."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--rooms', type=int, default=200)
    parser.add_argument('--resources', type=int, default=10)
    parser.add_argument('--humans', type=int, default=3)
    parser.add_argument('--limits', type=float, nargs='+', default=[2.0, 10.0, 30.0])
    parser.add_argument('--observations', type=int, nargs='+', default=[3103, 310_000])
    args = parser.parse_args(argv)
    print(f'{"command":<34} {"S":>6} {"wall s":>8} {"start":>7} {"ratio":>6} {"exit":>4}  '
          'last line')
    with tempfile.TemporaryDirectory(prefix='cohab-limit-') as tmp:
        building = Path(tmp) / 'building'
        subprocess.run([COHAB, 'scenario', 'generate', 'building', '--rooms', str(args.rooms),
                        '--resources', str(args.resources), '--humans', str(args.humans),
                        str(building)], check=True, capture_output=True)
        name = f'plan r{args.rooms} k{args.resources} h{args.humans}'
        for limit in args.limits:
            print(row(name, limit, *timed([COHAB, 'plan', str(building), '--time-limit',
                                           f'{limit:g}'])), flush=True)
        lines = (INSTANCE / 'obs.dat').read_text().splitlines()
        rng = random.Random(0)
        for count in args.observations:
            folder = Path(tmp) / f'obs{count}'
            shutil.copytree(INSTANCE, folder)
            (folder / 'obs.dat').write_text(''.join(rng.choice(lines) + '\n'
                                                    for _ in range(count)))
            size = (folder / 'obs.dat').stat().st_size
            for limit in args.limits:
                print(row(f'recognize {count} obs ({size / 1e6:.1f} MB)', limit,
                          *timed([COHAB, 'recognize', str(folder), '--json', '--time-limit',
                                  f'{limit:g}'])), flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
