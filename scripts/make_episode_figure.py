#!/usr/bin/env python3
"""Regenerate docs/episode.png: ./cohab python scripts/make_episode_figure.py [--out F] [-- ARGS].

Runs one closed-loop episode of the bundled USAR scenario on the node graph,
``sim usar --step-period 0.3 --steps 45 --plot docs/episode.png`` (ARGS are added to the sim
command line, e.g. ``-- --behaviour opportunism``), in a ROS domain of its own with
localhost-only discovery (``cohab_bringup.harness.free_domain``), and prints the episode as
sim does. The episode runs on wall-clock steps, so re-plan times (and, on a busy machine, a
late re-plan) may differ from run to run; the figure's content otherwise repeats.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

from cohab_bringup.harness import cohab_argv, free_domain, ros_env

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / 'docs' / 'episode.png'


def main(argv: list[str] | None = None) -> int:
    """Run the episode with --plot; sim's exit status."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--out', type=Path, default=OUT, help=f'the PNG (default {OUT})')
    parser.add_argument('--steps', type=int, default=45)
    parser.add_argument('--step-period', type=float, default=0.3)
    parser.add_argument('extra', nargs='*', help='more sim arguments (after --)')
    args = parser.parse_args(argv)
    command = cohab_argv('sim', 'usar', '--step-period', f'{args.step_period:g}',
                         '--steps', str(args.steps), '--plot', str(args.out), *args.extra)
    with free_domain() as domain:
        print(f'domain {domain}: {" ".join(["sim", *command[1:]])}', file=sys.stderr)
        return subprocess.run(command, env=ros_env(domain), check=False).returncode


if __name__ == '__main__':
    sys.exit(main())
