"""``eval``: the evaluation of section 4 (instance sets, runs), without ROS.

``eval generate OUT_DIR [--seed S] [--medkits M] [--per-cell N]`` writes the paper's 360
instances and the set's robot scenario (OUT_DIR/robot; see :mod:`cohab_eval.instances`);
``--scenario SCENARIO [--human NAME]`` draws the set in another scenario's world instead.
``eval run INSTANCES_DIR --out RESULTS_DIR ...`` runs recognition, the planner and the
simulation core on every instance (:mod:`cohab_eval.runner`). Exit codes: 0 done, 2 bad
input (one line on stderr); ``run`` returns the runner's code.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from pathlib import Path

from cohab_core.errors import CohabError, EvaluationError
from cohab_core.quirks import reading
from cohab_core.textfile import shown
from cohab_recognition.recognizer import METHODS

from .configs import CLOSED_CONFIGS, OPEN_LOOP, POSTERIORS, PROTOCOLS
from .instances import (
    MAX_MEDKITS,
    PER_CELL,
    ROBOT,
    generate_scenario_set,
    generate_set,
    robot_dir,
)

PROG = 'eval'
MAX_JOBS = 64
MAX_PER_CELL = 1000


def _bounded(low: int, high: int) -> type:
    """An argparse type: an integer in low..high."""
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f'expected an integer, got {text!r}') from None
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f'expected {low}..{high}, got {value}')
        return value
    parse.__name__ = 'int'
    return parse


def parser() -> argparse.ArgumentParser:
    """Build the command line of ``eval``."""
    p = argparse.ArgumentParser(prog=PROG, description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest='command', required=True, metavar='COMMAND')
    gen = sub.add_parser('generate', help="write the paper's instance set (section 4)",
                         description="Write the paper's 360 instances and OUT_DIR/robot, or "
                                     "a set of another scenario's world (--scenario).")
    gen.add_argument('out_dir', type=Path, metavar='OUT_DIR',
                     help='new, empty, or a previous set (whose folders are replaced)')
    gen.add_argument('--seed', type=int, default=0, metavar='S')
    gen.add_argument('--medkits', type=_bounded(1, MAX_MEDKITS), default=None, metavar='M',
                     help=f'medkits of the paper\'s world, 1..{MAX_MEDKITS} (default 2)')
    gen.add_argument('--scenario', metavar='SCENARIO',
                     help='draw the set in this scenario (folder, file or bundled name; e.g. '
                          'a generated building): Ψ from its human\'s hypothesis goal set')
    gen.add_argument('--human', metavar='NAME',
                     help='with --scenario: the human whose goals are recognised (default: '
                          'the first)')
    gen.add_argument('--per-cell', type=_bounded(1, MAX_PER_CELL), default=PER_CELL,
                     metavar='N', help=f'instances per (|Ψ|, observations) cell, 1..'
                                      f'{MAX_PER_CELL} (default {PER_CELL})')
    run = sub.add_parser('run', help='run the evaluation on an instance set',
                         description='Run the evaluation on an instance set.')
    run.add_argument('instances', type=Path, metavar='INSTANCES_DIR')
    run.add_argument('--out', type=Path, required=True, metavar='RESULTS_DIR',
                     help='new, empty, or a previous results folder (whose files are '
                          'replaced); another folder only with --force')
    run.add_argument('--force', action='store_true',
                     help='write into RESULTS_DIR whatever it holds (files of the same name '
                          'are replaced)')
    run.add_argument('--human', metavar='NAME',
                     help="the human's object in every instance (default: the one agent "
                          'object that obs.dat and hyps.dat name)')
    run.add_argument('--authors', type=Path, metavar='AUTHORS_CSV',
                     help="the authors' results (instance,T,time_s,cost,conflict,success): "
                          'their solve times beside ours in tables.md and figure 4')
    run.add_argument('--protocol', choices=[*PROTOCOLS, 'both', 'all'], default='live',
                     help='live (default: the graph\'s semantics), paper (the authors\' code; '
                          'both open loop: plan once), closed (re-plan every step, configs '
                          f'{", ".join(CLOSED_CONFIGS)} only); both = {" + ".join(OPEN_LOOP)}, '
                          f'all = {" + ".join(PROTOCOLS)}')
    run.add_argument('--robot', type=Path, metavar='SCENARIO',
                     help="the robot's scenario (default: INSTANCES_DIR/robot, else usar_eval)")
    run.add_argument('--posterior', choices=POSTERIORS, default=None,
                     help="the paper protocol's goal posterior: pipss (default: the authors', "
                          'Δ = C(G) − C(G+θ), one plan per goal), fast or exact (Ramírez and '
                          'Geffner with plan-graph or optimal costs); live and closed use the '
                          "robot scenario's recognition settings")
    run.add_argument('--quick', action='store_true', help='a small subset, for a smoke test')
    run.add_argument('--jobs', type=_bounded(1, MAX_JOBS), default=min(os.cpu_count() or 1,
                                                                        MAX_JOBS),
                     metavar='N', help=f'worker processes, 1..{MAX_JOBS} (default: CPUs)')
    run.add_argument('--seed', type=int, default=0, metavar='S')
    run.add_argument('--strict', action='store_true', help='PDDL quirks are errors, not warnings')
    run.add_argument('--method', choices=METHODS, default=None,
                     help="recognition method of the live and closed protocols (default: the "
                          "robot scenario's)")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``eval`` executable."""
    args = parser().parse_args(argv)
    try:
        if args.command == 'generate':
            folders = _generate(args)
            print(f'wrote {len(folders)} instances to {args.out_dir} '
                  f'(robot: {args.out_dir / ROBOT})')
            return 0
        return _run(args)
    except CohabError as err:
        return _fail(str(err))
    except OSError as err:
        return _fail(os_message(err))


def _generate(args: argparse.Namespace) -> list[Path]:
    if args.scenario is None:
        if args.human is not None:
            raise EvaluationError('--human needs --scenario')
        return generate_set(args.out_dir, seed=args.seed,
                            medkits=2 if args.medkits is None else args.medkits,
                            per_cell=args.per_cell)
    if args.medkits is not None:
        raise EvaluationError("--medkits is for the paper's world, not with --scenario")
    return generate_scenario_set(args.out_dir, args.scenario, seed=args.seed, human=args.human,
                                 per_cell=args.per_cell)


def _run(args: argparse.Namespace) -> int:
    try:
        from .runner import run_eval
    except ModuleNotFoundError as err:
        if err.name != f'{__package__}.runner':
            raise
        raise EvaluationError(f'run: {err.name} is not installed') from err

    protocols = {'both': OPEN_LOOP, 'all': PROTOCOLS}.get(args.protocol, (args.protocol,))
    if args.posterior is not None and 'paper' not in protocols:
        raise EvaluationError(f'--posterior is the paper protocol\'s; --protocol '
                              f'{args.protocol} uses the robot scenario\'s recognition settings')
    robot = args.robot if args.robot is not None else robot_dir(args.instances)
    with reading(args.strict, report=lambda w: print(w, file=sys.stderr)):
        return int(run_eval(instances=args.instances, out=args.out, protocols=tuple(protocols),
                            robot=robot, quick=args.quick, jobs=args.jobs, seed=args.seed,
                            posterior=args.posterior or POSTERIORS[0], human=args.human,
                            force=args.force, authors=args.authors, method=args.method))


def os_message(err: OSError) -> str:
    """An OSError in one line: the path and what is wrong, without ``[Errno N]``."""
    what = err.strerror or str(err)
    paths = [shown(p) for p in (err.filename, err.filename2) if p is not None]
    return f'{" -> ".join(paths)}: {what.lower()}' if paths else what


def _fail(message: str) -> int:
    print(f'{PROG}: error: {message}', file=sys.stderr)
    return 2


if __name__ == '__main__':
    sys.exit(main())
