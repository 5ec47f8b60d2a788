"""``belief SCENARIO``: print the robot's belief about each human (section 2.1, 2.2.1).

Usage: ``belief SCENARIO [--agent NAME] [--observe ACTION ...] [--obs-file FILE] [--json]
[--strict]``.
SCENARIO is a scenario file, a folder holding ``scenario.yaml``, or a bundled name
(``usar``). Observations, e.g. ``--observe '(move commander room8 room5)'``, advance the
believed state first; inapplicable ones are listed as rejected.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path

from cohab_core.errors import BeliefModelError
from cohab_core.human import Observation
from cohab_core.scenario import load_scenario
from cohab_core.textfile import read_text

from .belief import HumanBelief, load_beliefs


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog='belief', description=__doc__.splitlines()[0])
    p.add_argument('scenario', help='scenario file or folder, or a bundled name (usar)')
    p.add_argument('--agent', help='only this human (default: every human of the scenario)')
    p.add_argument('--observe', action='append', default=[], metavar='ACTION',
                   help="observed action, e.g. '(move commander room8 room5)'; repeatable")
    p.add_argument('--obs-file', type=Path, help='obs.dat-style file, one action a line')
    p.add_argument('--json', action='store_true', help='print one JSON object')
    p.add_argument('--strict', action='store_true', help='PDDL quirks are errors, not warnings')
    return p


def _observations(args: argparse.Namespace) -> list[str]:
    lines = list(args.observe)
    if args.obs_file:
        try:
            lines += [ln for ln in read_text(args.obs_file).splitlines() if ln.strip()]
        except OSError as err:
            raise BeliefModelError(f'cannot read observations: {err.strerror}',
                                   str(args.obs_file)) from err
    return lines


def describe(belief: HumanBelief) -> dict:
    """A JSON-ready view of one belief: state, Ψ with priors, observations."""
    return {
        'agent': belief.agent,
        'state': [str(f) for f in belief.believed_facts()],
        'hypotheses': [{'goal': h.name, 'prior': h.prior} for h in belief.hypotheses],
        'observations': [o.label for o in belief.observations],
        'rejected': [{'observation': r.observation.label, 'reason': r.reason}
                     for r in belief.rejected],
        'step': belief.step,
    }


def render(belief: HumanBelief, scenario: str) -> str:
    """The text report of one belief."""
    view = describe(belief)
    out = [f'agent {belief.agent} (scenario {scenario})',
           f'believed state ({len(view["state"])} atoms, statics omitted):']
    out += [f'  {atom}' for atom in view['state']]
    out.append(f'hypothesis goal set ({len(view["hypotheses"])} goals, prior  goal):')
    out += [f'  {h["prior"]:.4f}  {h["goal"]}' for h in view['hypotheses']]
    out.append(f'observations: {len(view["observations"])} accepted, '
               f'{len(view["rejected"])} rejected')
    out += [f'  {t:02d} {label}' for t, label in enumerate(view['observations'], start=1)]
    out += [f'  rejected {r["observation"]}: {r["reason"]}' for r in view['rejected']]
    return '\n'.join(out)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``belief`` executable."""
    args = _parser().parse_args(argv)
    try:
        scenario = load_scenario(args.scenario, strict=args.strict)
        for warning in scenario.warnings:
            print(warning, file=sys.stderr)
        beliefs = load_beliefs(scenario)
        if args.agent:
            scenario.human(args.agent)
            beliefs = {args.agent: beliefs[args.agent]}
        for text in _observations(args):
            obs = Observation.parse(args.agent or scenario.humans[0].agent, text)
            if obs.agent not in beliefs:
                raise BeliefModelError(f'observation {text!r}: no belief about {obs.agent!r}')
            beliefs[obs.agent].observe(obs)
    except BeliefModelError as err:
        print(f'belief: error: {err}', file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps({'scenario': scenario.name,
                          'beliefs': [describe(b) for b in beliefs.values()]}, indent=2))
    else:
        print('\n\n'.join(render(b, scenario.name) for b in beliefs.values()))
    return 0


if __name__ == '__main__':
    sys.exit(main())
