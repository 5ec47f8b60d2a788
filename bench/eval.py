#!/usr/bin/env python3
"""Wall time of the section 4 evaluation: generate the 360 instances, a full run, a quick run.

    ./cohab python bench/eval.py [--jobs 2] [--seed 0] [--keep DIR]

Each figure is the wall time of one command run as a subprocess through ./cohab (interpreter
start-up and imports included), in a temporary folder: ``eval generate SET`` (the paper's
360 instances), ``eval run SET --protocol both --jobs N`` (every instance, every
configuration, both protocols, the solve-time curves, the report) and the same with
``--quick``. ``--keep DIR`` leaves the set and both results there. Targets: full < 120 s,
quick < 30 s (with 2 jobs). Last line: ``generate_s=X full_s=Y quick_s=Z``.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

COHAB = Path(__file__).resolve().parent.parent / 'cohab'
TARGETS = {'full': 120.0, 'quick': 30.0}
"""Seconds a run should stay under (2 jobs)."""


def timed(*argv: str) -> float:
    """Seconds of ``./cohab eval ARGV...``; its output is kept only if it fails."""
    start = time.perf_counter()
    done = subprocess.run([str(COHAB), 'eval', *argv], capture_output=True, text=True,
                          check=False)
    seconds = time.perf_counter() - start
    if done.returncode != 0:
        sys.stderr.write(done.stdout + done.stderr)
        raise SystemExit(f'eval {" ".join(argv)}: exit {done.returncode}')
    summary = done.stdout.splitlines()
    print(f'  {summary[0] if summary else ""}', flush=True)
    return seconds


def bench(root: Path, jobs: int, seed: int) -> dict[str, float]:
    """Seconds of generate, the full run and the quick run under ``root``."""
    instances = root / 'set'
    seconds = {'generate': timed('generate', str(instances), '--seed', str(seed))}
    print(f'generate: {seconds["generate"]:.1f} s', flush=True)
    for name, extra in (('full', ()), ('quick', ('--quick',))):
        seconds[name] = timed('run', str(instances), '--out', str(root / f'res_{name}'),
                              '--protocol', 'both', '--jobs', str(jobs), '--seed', str(seed),
                              *extra)
        verdict = 'ok' if seconds[name] < TARGETS[name] else 'OVER'
        print(f'{name}: {seconds[name]:.1f} s (target < {TARGETS[name]:.0f} s: {verdict})',
              flush=True)
    return seconds


def main(argv: list[str]) -> int:
    """Run the benchmark; print the summary lines."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--jobs', type=int, default=2)
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--keep', type=Path, metavar='DIR',
                        help='write the set and the results here instead of a temp folder')
    args = parser.parse_args(argv)
    if not 1 <= args.jobs <= 64:
        parser.error(f'--jobs {args.jobs} must be in 1..64')
    if args.keep is not None:
        args.keep.mkdir(parents=True, exist_ok=True)
        seconds = bench(args.keep, args.jobs, args.seed)
    else:
        with tempfile.TemporaryDirectory(prefix='bench-eval-') as tmp:
            seconds = bench(Path(tmp), args.jobs, args.seed)
    print(f'eval, 360 instances, --protocol both, {args.jobs} jobs, seed {args.seed}')
    print(f'generate_s={seconds["generate"]:.1f} full_s={seconds["full"]:.1f} '
          f'quick_s={seconds["quick"]:.1f}')
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
