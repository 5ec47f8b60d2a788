"""Write goal-recognition benchmark instances of the USAR world (section 4's setup).

Each instance: Ψ = random triage goals ``(conducted_triage commander L), (not (has_medkit
commander))`` of size 2..11, a real goal picked at random in Ψ, and θ = the first 1..5
actions of an optimal plan for it from the commander's start (room7). Output folders
``pNN_psiP_obsK`` go under src/cohab_scenarios/scenarios/usar_gr/ (or ``--out``).

    ./cohab python scripts/make_gr_instances.py [--count 10] [--seed 2016] [--out DIR]
"""

from __future__ import annotations

import argparse
import random
import re
import sys
from pathlib import Path

from cohab_core.pddl import load_task
from cohab_recognition.benchmark import PLACEHOLDER, generate, triage_goals, write_instance

ROOT = Path(__file__).resolve().parent.parent
WORLD = ROOT / 'src' / 'cohab_scenarios' / 'scenarios' / 'usar_gr'


def template(problem_text: str) -> str:
    """The problem with ``<HYPOTHESIS>`` as its goal."""
    text, count = re.subn(r'\(:goal .*\)\)\n', f'(:goal (and {PLACEHOLDER}))\n', problem_text)
    if count != 1:
        raise SystemExit('make_gr_instances: could not find the one-line (:goal ...) to replace')
    return text


def main(argv: list[str] | None = None) -> int:
    """Write the instances; print their folders."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--count', type=int, default=10)
    parser.add_argument('--seed', type=int, default=2016)
    parser.add_argument('--out', type=Path, default=WORLD)
    args = parser.parse_args(argv)
    domain_text = (WORLD / 'domain.pddl').read_text()
    problem_text = (WORLD / 'commander.pddl').read_text()
    resources_text = (WORLD / 'resources.yaml').read_text()
    task = load_task(WORLD / 'domain.pddl', WORLD / 'commander.pddl')
    rng = random.Random(args.seed)
    for i in range(args.count):
        psi, obs = 2 + i % 10, 1 + i % 5
        made = generate(task, triage_goals(), psi, obs, rng)
        folder = write_instance(args.out / f'p{i + 1:02d}_psi{psi}_obs{obs}', domain_text,
                                template(problem_text), made.goals, made.observations,
                                made.real, resources_text)
        print(folder)
    return 0


if __name__ == '__main__':
    sys.exit(main())
