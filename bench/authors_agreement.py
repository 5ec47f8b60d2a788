#!/usr/bin/env python3
"""Per-instance agreement with the authors' results: C, U and S at each of their T.

    ./cohab python bench/authors_agreement.py INSTANCES AUTHORS_CSV [--posterior P]
        [--jobs N] [--results RESULTS_CSV] [--keep DIR]

Runs ``eval run INSTANCES --protocol paper --authors AUTHORS_CSV`` (as a subprocess, into a
temporary folder or ``--keep DIR``; ``--results`` reads a previous run's results.csv
instead) and matches its k1/k3 = 0.5 rows (configurations r0.5_T10, r0.5_T13, r0.5_T16:
the authors' k1 = 10, k2 = 100, k3 = 20) with the rows of AUTHORS_CSV
(``instance,T,time_s,cost,conflict,success``) by instance and T
(:func:`cohab_eval.authors.agreement`). Per T it prints how many rows agree (C equal, U and
S within 0.01), the means of C, U and S, ours and theirs, with their relative and absolute
difference, and the rows missing on either side. An undefined U (the plan holds no medkit)
counts as 0, as in their code. The run's first line and its notes on stderr are printed
first (with the load average: timings are noisy on a shared machine).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

from cohab_eval.authors import agreement, agreement_lines, read_authors
from cohab_eval.report import read_csv

COHAB = Path(__file__).resolve().parent.parent / 'cohab'


def run(instances: Path, authors: Path, out: Path, posterior: str | None, jobs: int) -> Path:
    """``eval run INSTANCES --protocol paper``; the results.csv it wrote."""
    argv = [str(COHAB), 'eval', 'run', str(instances), '--out', str(out), '--protocol',
            'paper', '--jobs', str(jobs), '--authors', str(authors)]
    if posterior:
        argv += ['--posterior', posterior]
    done = subprocess.run(argv, capture_output=True, text=True, check=False)
    if done.returncode != 0:
        sys.stderr.write(done.stdout + done.stderr)
        raise SystemExit(f'eval run: exit {done.returncode}')
    lines = done.stdout.splitlines()
    load = ', '.join(f'{x:.2f}' for x in os.getloadavg())
    print(f'{lines[0] if lines else ""} (load average {load})', flush=True)
    for line in done.stderr.splitlines():
        if line.startswith('eval: '):
            print(line)
    return out / 'results.csv'


def main() -> int:
    """Run (or read) the results and print the agreement per T."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument('instances', type=Path, metavar='INSTANCES')
    p.add_argument('authors_csv', type=Path, metavar='AUTHORS_CSV')
    p.add_argument('--posterior', default=None, help='eval run --posterior (default: its)')
    p.add_argument('--jobs', type=int, default=2)
    p.add_argument('--results', type=Path, help="a previous run's results.csv (no run)")
    p.add_argument('--keep', type=Path, help='run into this folder and keep it')
    args = p.parse_args()
    authors = read_authors(args.authors_csv)
    if args.results is not None:
        rows = read_csv(args.results)
    elif args.keep is not None:
        rows = read_csv(run(args.instances, args.authors_csv, args.keep, args.posterior,
                            args.jobs))
    else:
        with tempfile.TemporaryDirectory(prefix='cohab-agreement-') as tmp:
            rows = read_csv(run(args.instances, args.authors_csv, Path(tmp) / 'res',
                                args.posterior, args.jobs))
    print('\n'.join(agreement_lines(agreement(rows, authors))))
    return 0


if __name__ == '__main__':
    sys.exit(main())
