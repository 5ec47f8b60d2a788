"""``eval run``: every instance under the protocols asked for, every configuration, the report.

Per instance folder and protocol: ``protocol.prepare`` (recognition, profiles), then per
configuration of ``configs.CONFIGS`` the robot's plan (CP-SAT, proven optimal, or the
A* plan ignoring the human for ``optimal``), its C, U and S (``metrics``) and its execution
beside the human's real plan in the simulation core (``execute``: F); under ``closed``,
per configuration of ``configs.CLOSED_CONFIGS`` one closed-loop episode (``closed``). Then
the solve-time curves of figure 4 (open-loop protocols only: a closed loop's first solve is
live's): T = 10..60 on a seeded sample of the instances, and 2..8 medkits at T = 10 on small
sets generated with ``instances.generate_set``. Work is spread over
``jobs`` processes by instance; each process keeps one ``Planner`` (its state graphs) and
one world per instance set. A bad instance folder is reported by name and skipped.
"""

from __future__ import annotations

import math
import multiprocessing
import random
import sys
import tempfile
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from cohab_core.errors import CohabError, EvaluationError
from cohab_core.pddl import load_domain
from cohab_planner.solve import Planner
from cohab_recognition.benchmark import load_instance

from . import instances as instance_sets
from .authors import read_authors
from .closed import closed_rows
from .configs import CONFIGS, HORIZONS, K2, MEDKIT_T, MEDKITS, PROTOCOLS, Config
from .execute import execute
from .metrics import expected
from .protocol import (
    Case,
    RobotSide,
    check_posterior,
    config_horizon,
    optimal_plan,
    planning_problem,
    prepare,
    robot_side,
    settings_for,
    world_of,
)
from .report import check_results_folder, summary, write_report
from .robot_model import robot_note

TIME_LIMIT = 60.0
"""Seconds per solve; a solve that is not proven optimal within it is reported as such."""
QUICK_PER_CELL = 1
"""--quick: instances per (|Ψ|, #obs) cell kept, drawn with the run's seed."""
QUICK_CELLS = 6
"""--quick: number of cells kept."""
CURVE_INSTANCES = (6, 2)
"""Instances sampled for the T curve (full run, --quick)."""
MEDKIT_INSTANCES = (3, 1)
"""Instances generated per medkit count for figure 4b (full run, --quick)."""


@dataclass(frozen=True)
class Task:
    """One unit of work for a process."""

    kind: str  # 'instance' | 'horizon' | 'medkits'
    folder: Path
    robot: Path
    protocols: tuple[str, ...]
    medkits: int = 2
    posterior: str = 'pipss'
    human: str | None = None
    method: str | None = None


_PLANNER: Planner | None = None
_ROBOTS: dict[tuple[Path, str | None], RobotSide] = {}


def _planner() -> Planner:
    global _PLANNER
    if _PLANNER is None:
        _PLANNER = Planner()
    return _PLANNER


def _robot(path: Path, method: str | None = None) -> RobotSide:
    side = _ROBOTS.get((path, method))
    if side is None:
        side = _ROBOTS[(path, method)] = robot_side(path, method)
    return side


def instance_rows(case: Case, robot: RobotSide, world: Any,
                  configs: Sequence[Config] = CONFIGS) -> list[dict[str, Any]]:
    """The result rows of one prepared case, one per configuration (configs.ROW_FIELDS)."""
    rows = []
    for config in configs:
        row: dict[str, Any] = {
            'instance': case.name, 'psi': case.psi, 'obs': case.obs, 'protocol': case.protocol,
            'config': config.name, 'T': config.T, 'k1': None, 'k2': K2, 'k3': config.k3,
            'recognition_s': case.recognition_s, 'real_rank': case.real_rank,
            'real_posterior': case.real_posterior}
        problem = planning_problem(case, robot, config)
        row.update(k1=problem.weights.k1, T=config_horizon(case, config))
        if config.optimal:
            start = time.perf_counter()
            steps: tuple = optimal_plan(case.task)
            row.update(status='optimal-plan', solve_s=time.perf_counter() - start,
                       C=math.fsum(op.cost for op in steps), U=None, S=None)
        else:
            result = _planner().solve(problem, workers=1, time_limit=TIME_LIMIT)
            row.update(status=result.status, solve_s=result.seconds)
            if not result.solved:
                rows.append(row)
                continue
            steps = result.steps
            index = {op: k for k, op in enumerate(problem.operators)}
            quality = expected(problem, [None if op is None else index[op] for op in steps],
                               paper=case.protocol == 'paper')
            row.update(C=quality.C, U=quality.U, S=quality.S)
        run = execute(world, world.humans[0], case.human_plan, steps, case.robot_start)
        row.update(F=int(run.actual_conflict), conflicts=len(run.conflicts),
                   robot_failed=int(bool(run.failures)), robot_goal=int(run.robot_goal))
        rows.append(row)
    return rows


def _work(task: Task) -> tuple[str, list[dict[str, Any]], str]:
    """(kind, rows, error) of one task; an error names the folder and what was wrong."""
    try:
        robot = _robot(task.robot, task.method)
        instance = load_instance(task.folder, task.human)
        world = world_of(instance, robot)
        rows: list[dict[str, Any]] = []
        for protocol in task.protocols:
            case = prepare(instance, robot, protocol, task.posterior)
            if task.kind == 'instance':
                rows += (closed_rows(instance, case, robot, world, _planner(),
                                     time_limit=TIME_LIMIT) if protocol == 'closed'
                         else instance_rows(case, robot, world))
                continue
            horizons = HORIZONS if task.kind == 'horizon' else (MEDKIT_T,)
            for T in horizons:
                problem = planning_problem(case, robot, Config(f'T{T}', T))
                result = _planner().solve(problem, workers=1, time_limit=TIME_LIMIT)
                rows.append({'curve': task.kind, 'protocol': protocol, 'instance': case.name,
                             'T': problem.horizon + (protocol == 'paper'),
                             'medkits': task.medkits, 'status': result.status,
                             'solve_s': result.seconds})
        return task.kind, rows, ''
    except (CohabError, OSError, ValueError) as err:
        return task.kind, [], f'{task.folder.name}: {err}'


def instance_folders(instances: Path) -> list[Path]:
    """The instance folders of a set: its sub-folders except ``robot`` and hidden ones."""
    if not instances.is_dir():
        raise EvaluationError('not a folder', str(instances))
    folders = sorted(p for p in instances.iterdir() if p.is_dir()
                     and p.name != instance_sets.ROBOT and not p.name.startswith('.'))
    if not folders:
        if all((instances / name).is_file() for name in ('domain.pddl', 'template.pddl')):
            raise EvaluationError('this is an instance folder: give the folder that holds it '
                                  f'({instances.resolve().parent})', str(instances))
        raise EvaluationError('no instance folders in it', str(instances))
    return folders


def robot_notes(folders: Sequence[Path], side: RobotSide) -> list[str]:
    """What ``robot_model.robot_note`` says for each domain the folders hold (once each).

    A robot side no instance domain can take is an EvaluationError; an unreadable domain is
    left to the instance's own run to report.
    """
    notes: list[str] = []
    seen: set[str] = set()
    for folder in folders:
        try:
            text = (folder / 'domain.pddl').read_text()
        except (OSError, UnicodeError):
            continue
        if text in seen:
            continue
        seen.add(text)
        try:
            domain = load_domain(folder / 'domain.pddl')
        except CohabError:
            continue
        note = robot_note(side.problem, side.domain, side.paper_robot, domain)
        if note is not None and note not in notes:
            notes.append(note)
    return notes


def quick_subset(folders: Sequence[Path], seed: int) -> list[Path]:
    """QUICK_CELLS (|Ψ|, #obs) cells, QUICK_PER_CELL instances each, drawn with ``seed``."""
    cells: dict[tuple[int, int] | str, list[Path]] = {}
    for folder in folders:
        cell = instance_sets.instance_cell(folder)
        cells.setdefault((cell[1], cell[2]) if cell else folder.name, []).append(folder)
    rng = random.Random(seed)
    keys = sorted(cells, key=str)
    chosen = rng.sample(keys, min(QUICK_CELLS, len(keys)))
    return sorted(f for k in chosen for f in rng.sample(cells[k], min(QUICK_PER_CELL,
                                                                      len(cells[k]))))


def _progress(results: Iterator, total: int) -> Iterator:
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover - tqdm is a declared dependency
        return results
    return tqdm(results, total=total, desc='eval', unit='task', file=sys.stderr,
                disable=None, leave=False)


def run_eval(*, instances: Path, out: Path, protocols: tuple[str, ...] = ('live',),
             robot: Path | None = None, quick: bool = False, jobs: int = 1,
             seed: int = 0, posterior: str = 'pipss', human: str | None = None,
             force: bool = False, authors: Path | None = None,
             method: str | None = None) -> int:
    """Run the evaluation and write the report; 0 when at least one instance ran.

    ``posterior``: the paper protocol's (``protocol.POSTERIORS``); ``human``: the human's
    object in every instance (default: found, ``benchmark.instance_agent``); ``force``:
    write into ``out`` whatever it holds (``report.check_results_folder``); ``authors``:
    the authors' results CSV, whose solve times tables.md and figure 4 compare;
    ``method``: the recognition method of the live and closed protocols (None: the robot
    scenario's ``parameters.method``).
    """
    start = time.perf_counter()
    for protocol in protocols:
        if protocol not in PROTOCOLS:
            raise EvaluationError(f'unknown protocol {protocol!r} (known: {", ".join(PROTOCOLS)})')
    check_posterior(posterior)
    out = check_results_folder(out, force)
    reference = read_authors(authors) if authors is not None else ()
    instances = Path(instances)
    robot_path = Path(robot) if robot else instance_sets.robot_dir(instances)
    side = robot_side(robot_path, method)  # a bad robot side fails here, once
    settings_for('live', side)  # so does a bad method
    folders = instance_folders(instances)
    for note in robot_notes(folders, side):
        print(f'eval: {note}', file=sys.stderr)
    out.mkdir(parents=True, exist_ok=True)  # an unwritable place fails now, not after the run
    if quick:
        folders = quick_subset(folders, seed)
    full = 0 if not quick else 1
    rng = random.Random(seed)
    curve = sorted(rng.sample(folders, min(CURVE_INSTANCES[full], len(folders))))
    tasks = [Task('instance', f, robot_path, protocols, posterior=posterior, human=human,
                  method=method) for f in folders]
    # the closed loop's first solve is live's: the curves time the open-loop protocols only
    timed = tuple(p for p in protocols if p != 'closed')
    tasks += [Task('horizon', f, robot_path, timed, posterior=posterior, human=human,
                   method=method) for f in curve if timed]
    with tempfile.TemporaryDirectory(prefix='cohab-eval-') as tmp:
        # figure 4b varies the medkits of the paper's world: not for another scenario's set
        for medkits in MEDKITS if timed and instance_sets.is_paper_world(side.scenario) else ():
            made = instance_sets.generate_set(Path(tmp) / f'm{medkits}', seed, medkits,
                                              sizes=(4,), observations=(3,),
                                              per_cell=MEDKIT_INSTANCES[full])
            mk_robot = instance_sets.robot_dir(Path(tmp) / f'm{medkits}')
            tasks += [Task('medkits', f, mk_robot, timed, medkits, posterior, method=method)
                      for f in made]
        rows, timing, skipped = _run(tasks, jobs)
    if not rows:
        for line in skipped:
            print(f'eval: skipped {line}', file=sys.stderr)
        raise EvaluationError('no instance could be run', str(instances))
    world = None if instance_sets.is_paper_world(side.scenario) else side.scenario.name
    paths = write_report(out, rows, timing, [s.split(':', 1)[0] for s in skipped], world,
                         reference)
    for line in skipped:
        print(f'eval: skipped {line}', file=sys.stderr)
    print('\n'.join(_summary_lines(rows, len(folders), len(skipped),
                                   time.perf_counter() - start, jobs)))
    print(f'wrote {", ".join(str(p) for p in paths)}')
    return 0


def _run(tasks: Sequence[Task], jobs: int) -> tuple[list[dict], list[dict], list[str]]:
    rows: list[dict] = []
    timing: list[dict] = []
    skipped: list[str] = []
    if jobs > 1:
        ctx = multiprocessing.get_context('fork')
        with ctx.Pool(min(jobs, len(tasks))) as pool:
            results = list(_progress(pool.imap_unordered(_work, tasks, chunksize=2),
                                     len(tasks)))
    else:
        results = list(_progress(map(_work, tasks), len(tasks)))
    for kind, got, error in results:
        if error:
            skipped.append(error if kind == 'instance' else f'{error} ({kind} curve)')
        elif kind == 'instance':
            rows += got
        else:
            timing += got
    rows.sort(key=lambda r: (r['protocol'], r['instance'], r['config']))
    timing.sort(key=lambda r: (r['curve'], r['protocol'], r['medkits'], r['instance'], r['T']))
    return rows, timing, sorted(skipped)


def _summary_lines(rows: list[dict], n: int, skipped: int, seconds: float,
                   jobs: int) -> list[str]:
    episodes = sum(1 for r in rows if r['protocol'] == 'closed')
    solves = sum(1 for r in rows if r['status'] != 'optimal-plan') - episodes
    work = ([f'{solves} solves'] if solves or not episodes else []) + \
        ([f'{episodes} closed-loop episodes'] if episodes else [])
    lines = [f'eval: {n} instances ({skipped} skipped), {" and ".join(work)} in '
             f'{seconds:.1f} s with {jobs} jobs']
    width = max(len(p) for p in PROTOCOLS)
    for protocol, data in summary(rows).items():
        for name, c in data['configs'].items():
            def fmt(v: float | None, d: int = 3) -> str:
                return '-' if v is None else f'{v:.{d}f}'
            lines.append(f'{protocol:<{width}} {name:<10} C {fmt(c["C"], 2)}  U {fmt(c["U"])}  '
                         f'S {fmt(c["S"])}  F {fmt(c["F"], 1)}%  goal {fmt(c["goal"], 1)}%  '
                         f'solved {c["solved"]}/{c["n"]}')
    return lines
