"""Regenerate the evaluation report of docs/evaluation.md (tables and figures).

Generates the paper's 360 instances (seed 0) in a temporary folder, runs the three protocols with
``--jobs 2`` and copies ``tables.md`` and the PNG figures into ``docs/evaluation/``
(results.csv and timing.csv stay out of the repository: ``--keep DIR`` keeps the whole
results folder there). ``--authors CSV``: the authors' results, whose solve times tables.md
and figures 4a and 4b show beside ours (``eval run --authors``).

    ./cohab python scripts/make_evaluation.py [--seed 0] [--jobs 2] [--keep DIR] [--authors CSV]
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
import time
from pathlib import Path

from cohab_eval.cli import main as eval_main

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / 'docs' / 'evaluation'


def main() -> int:
    """Generate, run, copy; print what was written and how long it took."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument('--seed', type=int, default=0)
    p.add_argument('--jobs', type=int, default=2)
    p.add_argument('--keep', type=Path, help='also keep the whole results folder here')
    p.add_argument('--authors', type=Path, help="the authors' results CSV (eval run --authors)")
    args = p.parse_args()
    with tempfile.TemporaryDirectory(prefix='cohab-evaluation-') as tmp:
        instances, results = Path(tmp) / 'instances', Path(tmp) / 'results'
        start = time.perf_counter()
        if eval_main(['generate', str(instances), '--seed', str(args.seed)]) != 0:
            return 1
        extra = ['--authors', str(args.authors)] if args.authors else []
        if eval_main(['run', str(instances), '--out', str(results), '--protocol', 'all',
                      '--jobs', str(args.jobs), '--seed', str(args.seed), *extra]) != 0:
            return 1
        seconds = time.perf_counter() - start
        DOCS.mkdir(parents=True, exist_ok=True)
        for old in DOCS.glob('*.png'):
            old.unlink()
        for path in [results / 'tables.md', *sorted(results.glob('*.png'))]:
            shutil.copy2(path, DOCS / path.name)
        if args.keep:
            shutil.copytree(results, args.keep, dirs_exist_ok=True)
    print(f'make_evaluation: docs/evaluation/ updated in {seconds:.1f} s', file=sys.stderr)
    return 0


if __name__ == '__main__':
    sys.exit(main())
