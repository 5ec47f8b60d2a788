"""``plan SCENARIO``: the robot's plan for a scenario in the paper's listing (section 3).

Prints one step a line (``01 MOVE_ROBOT_ROOM1_HALL1``, ``NOOP``), then the cost, the
objective terms, the status and the solve time, and in negotiation the request sentence;
``--json`` prints one JSON object instead. Profiles come from ``--profiles FILE`` (YAML,
see :mod:`cohab_planner.profiles_io`) or else from the recognition pipeline with each
human's believed goal as the singleton Ψ (as section 3 does). Exit codes: 0 a plan,
1 no plan (INFEASIBLE / UNKNOWN, with the reason), 2 bad input (one line on stderr), 130
interrupted (Ctrl-C: ``plan: interrupted``).

``--time-limit S`` bounds the whole command: reading and grounding the tasks (which cannot
be interrupted), the recognition and plan prediction of every human (until half of the
time left after grounding has passed, shared equally among the humans not yet done: a
goal whose optimal search is cut short is predicted by a greedy plan, or without plans
if even that fails, said on stderr), and the solve (the rest, at least MIN_TIME_LIMIT).
Long work prints its stages on stderr (``cohab_recognition.progress``).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Callable, Sequence
from typing import Any

from cohab_core.errors import CohabError, PlanningError
from cohab_core.names import load_agent_task
from cohab_core.plan import PlanResult
from cohab_core.profile import ProfileSet
from cohab_core.scenario import Scenario, load_scenario
from cohab_recognition.progress import Progress

from .problem import PRESETS, WEIGHTS, PlanningProblem
from .profiles_io import read_profiles
from .replanning import Replanner, resolve_settings
from .solve import ENCODINGS, MAX_TIME_LIMIT, MIN_TIME_LIMIT

PROG = 'plan'
TIME_LIMIT = 25.0
"""Default --time-limit: a cold plan of a 200-room building ends within 30 s (its grounding
takes 6-20 s; the solve gets what recognition leaves)."""


def parser() -> argparse.ArgumentParser:
    """Build the command line of ``plan``."""
    p = argparse.ArgumentParser(prog=PROG, description=__doc__.splitlines()[0])
    p.add_argument('scenario', help='scenario file or folder, or a bundled name such as usar')
    p.add_argument('--behaviour', choices=list(PRESETS),
                   help="weights preset (default: the scenario's 'behaviour' parameter, "
                        'else compromise)')
    p.add_argument('--horizon', type=int, metavar='T',
                   help="plan length (default: the scenario's 'horizon' parameter, else the "
                        "behaviour preset's: 12, or 20 for opportunism)")
    p.add_argument('--profiles', metavar='FILE', help='profiles YAML instead of recognition')
    p.add_argument('--encoding', choices=ENCODINGS, default='auto')
    p.add_argument('--time-limit', type=float, default=TIME_LIMIT, metavar='S',
                   help='time limit of the whole command, seconds (loading, recognition and '
                        'prediction, solve; default %(default)g)')
    p.add_argument('--workers', type=int, default=2)
    for name in WEIGHTS:
        p.add_argument(f'--{name}', type=float, help=f'override the preset weight {name}')
    p.add_argument('--json', action='store_true', help='print one JSON object')
    p.add_argument('--strict', action='store_true', help='PDDL quirks are errors, not warnings')
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``plan`` executable."""
    args = parser().parse_args(argv)
    deadline = time.monotonic() + args.time_limit
    try:
        with Progress(PROG) as progress:
            replanner, profiles = build_replanner(args, deadline, progress)
            progress('solving')
            replanner.time_limit = max(MIN_TIME_LIMIT, deadline - time.monotonic())
            result = replanner.solve(replanner.problem(profiles))
    except (CohabError, OSError) as err:
        return _fail(str(err))
    except KeyboardInterrupt:
        print(f'{PROG}: interrupted', file=sys.stderr)
        return 130
    print(json.dumps(as_json(result)) if args.json else '\n'.join(as_text(result)))
    return 0 if result.solved else 1


def build_replanner(args: argparse.Namespace, deadline: float | None = None,
                    progress: Callable[[str], None] | None = None,
                    ) -> tuple[Replanner, ProfileSet]:
    """The re-planning core for parsed arguments (the node's rules) and the profiles.

    ``deadline`` (``time.monotonic()`` seconds): recognition stops at half the time left
    after loading (module docstring); ``progress`` is told of each stage.
    """
    if not MIN_TIME_LIMIT <= args.time_limit <= MAX_TIME_LIMIT:  # before any work
        raise PlanningError(f'time limit {args.time_limit:g} must be in [{MIN_TIME_LIMIT:g}, '
                            f'{MAX_TIME_LIMIT:g}] seconds')
    say = progress if progress is not None else (lambda _: None)
    say(f'loading {args.scenario}')
    scenario = load_scenario(args.scenario, strict=args.strict)
    for warning in scenario.warnings:
        print(warning, file=sys.stderr)
    if scenario.robot is None:
        raise PlanningError(f'{scenario.path}: the scenario has no robot')
    given = {n: getattr(args, n) for n in WEIGHTS}
    try:
        settings = resolve_settings(scenario.parameters, where=str(scenario.path),
                                    behaviour=args.behaviour, horizon=args.horizon, **given)
    except PlanningError as err:  # a bad weight is the command line's
        options = [f'--{n} {v:g}' for n, v in given.items() if v is not None]
        named = [o for o in options if o.split()[0][2:] in err.reason.split()]
        if not named or err.path:
            raise
        raise PlanningError(f'{" ".join(named)}: {err.reason}') from None
    say(f'{scenario.robot.agent}: reading and grounding his task')
    task = load_agent_task(scenario, scenario.robot)
    profiles = (read_profiles(args.profiles) if args.profiles
                else recognised(scenario, deadline, say))
    say('building the planning problem')
    replanner = Replanner(task, scenario.resources, scenario.robot.agent, settings,
                          encoding=args.encoding, time_limit=args.time_limit,
                          workers=args.workers)
    return replanner, profiles


def build_problem(args: argparse.Namespace) -> PlanningProblem:
    """The planning problem ``plan`` solves for parsed arguments."""
    replanner, profiles = build_replanner(args)
    return replanner.problem(profiles)


def recognised(scenario: Scenario, deadline: float | None = None,
               progress: Callable[[str], None] | None = None) -> ProfileSet:
    """Profiles of every human's predicted plans for his believed goal (section 3).

    Prediction stops at half the time left before ``deadline`` once the tasks are
    grounded; a goal left without plans is said on stderr.
    """
    from cohab_belief.belief import load_beliefs
    from cohab_core.human import Hypothesis
    from cohab_recognition.pipeline import RecognitionSettings, scenario_pipelines
    from cohab_recognition.profiles import merge

    beliefs = load_beliefs(scenario, progress)
    pipelines = scenario_pipelines(scenario, RecognitionSettings.of_scenario(scenario), beliefs)
    stop = None if deadline is None else time.monotonic() + (deadline - time.monotonic()) / 2
    sets = []
    try:
        for left, (agent, belief) in zip(range(len(beliefs), 0, -1), beliefs.items(), strict=True):
            share = None if stop is None else time.monotonic() + (stop - time.monotonic()) / left
            out = pipelines[agent].run([Hypothesis(belief.task.goal, 1.0)], [],
                                       deadline=share, progress=progress)
            for p in out.predictions:
                if not p.complete:
                    print(f'{PROG}: {agent}: no predicted plan for {p.name} within the time '
                          'limit; his profiles leave it out', file=sys.stderr)
                elif not p.optimal:
                    print(f'{PROG}: {agent}: no optimal plan for {p.name} within the time '
                          'limit; his profiles follow a greedy plan', file=sys.stderr)
            sets.append(out.profiles)
    finally:
        for pipeline in pipelines.values():
            pipeline.close()
    return merge(sets)


def as_text(result: PlanResult) -> list[str]:
    """Render the listing, then cost, objective terms, status, time and the request."""
    lines = result.listing() if result.solved else []
    terms = result.terms
    if result.solved:
        lines.append(f'cost: {result.cost:g}')
    if terms:
        lines.append(f'objective: {terms["objective"]:g} (cost {terms["cost"]:g}, conflict '
                     f'{terms["conflict"]:g}, demand {terms["demand"]:g}, deviation '
                     f'{terms["deviation"]:g})')
    lines.append(f'status: {result.status}' + (f' ({result.reason})' if result.reason else ''))
    lines.append(f'time: {result.seconds:.3f} s ({result.encoding})')
    lines += [f'request: {r.sentence}' for r in result.requests]
    return lines


def as_json(result: PlanResult) -> dict[str, Any]:
    """Render the ``--json`` object: steps, cost, status, seconds, request, details."""
    names = [line.split(' ', 1)[1] for line in result.listing()]
    return {'steps': [{'index': i, 'name': n} for i, n in enumerate(names, start=1)],
            'cost': result.cost if result.solved else None, 'status': result.status,
            'seconds': result.seconds,
            'request': ' '.join(r.sentence for r in result.requests) or None,
            'objective': result.objective if result.solved else None,
            'terms': result.terms, 'horizon': result.horizon, 'behaviour': result.behaviour,
            'encoding': result.encoding, 'reason': result.reason}


def _fail(message: str) -> int:
    print(f'{PROG}: error: {message}', file=sys.stderr)
    return 2


if __name__ == '__main__':
    sys.exit(main())
