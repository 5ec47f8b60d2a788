#!/usr/bin/env python3
"""How long a closed-loop episode takes on the lockstep clock (or, to compare, the wall clock).

    ./cohab python bench/sim_clock.py [--scenario usar] [--behaviour compromise] [--runs 3]
                                      [--clock lockstep|wall] [--steps 30]

Runs ``./cohab sim SCENARIO --clock CLOCK --json`` ``--runs`` times, each in a free ROS domain
(localhost-only), and times two spans per run: the whole command (start-up of 7-8 node
processes, lifecycle transitions, the episode, shutdown) and the episode itself, from the
runner's ``graph active`` line to the JSON report. Last line: ``episode_median_s=X
total_median_s=Y``. Target (the closed-loop quality issue): a 30-step usar episode under
lockstep in under 5 s.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import threading
import time
from pathlib import Path

from cohab_bringup.harness import free_domain, ros_env

ROOT = Path(__file__).resolve().parents[1]


def one_run(args: argparse.Namespace) -> tuple[float, float, dict]:
    """(episode s, total s, summary) of one sim run."""
    with free_domain() as domain:
        start = time.monotonic()
        proc = subprocess.Popen(
            [str(ROOT / 'cohab'), 'sim', args.scenario, '--behaviour', args.behaviour,
             '--clock', args.clock, '--steps', str(args.steps), '--json'],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ros_env(domain))
        active: list[float] = []

        def watch() -> None:
            for line in proc.stderr:
                if 'graph active' in line and not active:
                    active.append(time.monotonic())
        reader = threading.Thread(target=watch, daemon=True)
        reader.start()
        out = proc.stdout.read()
        done = time.monotonic()
        proc.wait(timeout=60)
        reader.join(timeout=5)
    report = json.loads(next(line for line in out.splitlines() if line.startswith('{')))
    return done - (active[0] if active else start), done - start, report['summary']


def main(argv: list[str]) -> int:
    """Run the benchmark; print one line per run and the summary."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--scenario', default='usar')
    parser.add_argument('--behaviour', default='compromise')
    parser.add_argument('--clock', choices=('lockstep', 'wall'), default='lockstep')
    parser.add_argument('--steps', type=int, default=30)
    parser.add_argument('--runs', type=int, default=3)
    args = parser.parse_args(argv)
    if not 1 <= args.runs <= 100 or not 1 <= args.steps <= 1000:
        parser.error('--runs must be in 1..100, --steps in 1..1000')
    episodes, totals = [], []
    for i in range(args.runs):
        episode, total, summary = one_run(args)
        episodes.append(episode)
        totals.append(total)
        print(f'run {i + 1}: episode {episode:.2f} s, total {total:.2f} s, {summary["steps"]} '
              f'steps, robot goal step {summary["robot_goal_step"]}, regret '
              f'{summary["regret_steps"]}', flush=True)
    print(f'episode_median_s={statistics.median(episodes):.2f} '
          f'total_median_s={statistics.median(totals):.2f}')
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
