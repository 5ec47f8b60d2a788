"""Fast Downward as the search backend: A* with LM-cut on the compiled task (section 2.2.2).

``fd_search`` answers the same queries as ``cohab_core.search.astar`` (C(G), C(G+θ),
C(G−θ), one optimal plan) with the ``downward`` search binary that the
``up-fast-downward`` package ships, on a SAS+ task written straight from the ground task,
so the PDDL is translated once per problem (``cohab_core.pddl.ground``), never per search:

- the task is first projected on the facts relevant to the goal and θ
  (``cohab_core.search.project``), as the in-process A* does: the operators that affect
  none of them are left out; each fact of the task is a binary variable (value 0: it
  holds; the ones left out never change);
- θ = <o_1, ..., o_n> is the counter of ``compile``, here one variable with values 0..n:
  an operator that explains some o_{k+1} (it, or one of its variants) gets one copy per
  counter value v, ``v -> v+1`` where it explains o_{v+1} and ``v`` kept otherwise, so
  it advances the counter exactly where greedy matching does. G+θ adds the goal
  counter = n; for G−θ the counter has values 0..n−1 and the copy that would reach n
  does not exist (no plan embeds θ).
  Operators (copies) that change nothing after the projection are left out (FD refuses
  them, and they are never of use);
- A* with LM-cut (or iPDB, ``HEURISTICS``) is admissible, so the plan found is optimal.
  Exit code 0 (plan) and 11 (proven unsolvable) are complete answers; a limit
  (``max_time`` reached, the wall-clock limit, out of memory: 12, 22-24, a signal) ends
  with ``complete=False`` and the last ``f = N`` layer FD reported as the lower bound; so
  does a cost cap, FD being stopped as soon as it reports a layer at the cap; any other
  exit code (FD refusing its input, a crash) is a RecognitionError with FD's last line;
- ``SearchLimits.stop`` set while FD runs kills its process (checked every POLL_SECONDS)
  and raises SearchInterruptedError.

Each call is one subprocess (about 30 ms of start-up on top of the search), so per-goal
parallelism needs only threads.
"""

from __future__ import annotations

import contextlib
import functools
import importlib.util
import os
import re
import signal
import subprocess
import tempfile
import threading
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from cohab_core.cache import IdentityCache
from cohab_core.errors import RecognitionError
from cohab_core.relaxed import INF
from cohab_core.search import (
    DEFAULT_LIMITS,
    ObservationMode,
    ObservedLike,
    Query,
    SearchInterruptedError,
    SearchLimits,
    SearchResult,
    Space,
    compile_query,
    project,
)
from cohab_core.task import Goal, GroundTask, Operator, State, indices, union

HEURISTICS = {
    'lmcut': 'lmcut()',
    'pdb': 'ipdb(max_time={build:g})',
    'hmax': 'hmax()',
}
"""FD's admissible heuristics offered: LM-cut, iPDB (pattern databases grown by hill
climbing for at most ``PDB_SECONDS``, or a fifth of the search's limit if less), h_max."""

DEFAULT_HEURISTIC = 'lmcut'
LARGE_TASK = 5000
"""Operators past which a task is *large*: the ``auto`` planner searches it with FD's h_max
(LM-cut's cost per state grows with them: a building of 200 rooms, 12,000 operators,
10-40 ms a state, 0.5-3.2 s a search against h_max's 0.2-0.6 s; iPDB finds no useful
pattern among as many binary variables, its initial estimate there 1 after 30 s)."""
PDB_SECONDS = 0.3
FD_SEARCH = 'astar({heuristic}, max_time={seconds:g})'
"""The search configuration: A* with an admissible heuristic, time-limited."""
FD_GREEDY = 'lazy_greedy([ff()], preferred=[ff()], max_time={seconds:g})'
"""A satisficing search (greedy best-first with h_FF and preferred operators): a plan, fast,
not necessarily optimal (``greedy_search``)."""

FD_MEMORY_MB = 4096
"""Address-space limit of one ``downward`` process (it ends with exit code 22 past it)."""

GRACE_SECONDS = 2.0
"""Wall-clock time past ``max_seconds`` before a search that did not stop is killed."""

POLL_SECONDS = 0.05
"""How often a running FD search looks at its ``stop`` event."""

_EXIT_PLAN, _EXIT_UNSOLVABLE = 0, 11
_EXIT_LIMITS = frozenset({12, 22, 23, 24})  # incomplete, out of memory / time
_F_LAYER = re.compile(rb'\bf = (\d+)')


@functools.cache
def downward_binary() -> Path:
    """The ``downward`` search binary of the ``up-fast-downward`` package.

    RecognitionError if the package (or its binary) is missing.
    """
    spec = importlib.util.find_spec('up_fast_downward')
    roots = spec.submodule_search_locations if spec is not None else None
    if roots:
        for root in roots:
            path = Path(root) / 'downward' / 'builds' / 'release' / 'bin' / 'downward'
            if path.is_file() and os.access(path, os.X_OK):
                return path
    raise RecognitionError('planner fd: no Fast Downward binary (install the pip package '
                           'up-fast-downward, as requirements.txt does)')


def available() -> bool:
    """Whether the fd backend can run here."""
    try:
        downward_binary()
    except RecognitionError:
        return False
    return True


@dataclass(frozen=True)
class SasTask:
    """A SAS+ task in FD's text format; operator ``o<j>`` of a plan is ``ops[j]``."""

    text: str
    ops: tuple[Operator, ...]


def _value_name(task: GroundTask, i: int) -> str:
    fact = task.facts[i]
    return f'{fact.predicate}({", ".join(fact.args)})'


def sas_task(task: GroundTask, query: Query, init: State | None = None,
             alternatives: Sequence[tuple[int, int]] = ()) -> SasTask:
    """The query's compiled task as SAS+ text (module docstring).

    ``alternatives``: (positive, negative) goal masks of several goals, any of which will
    do (a disjunctive goal: a variable ``reached`` set by one zero-cost operator ``g<i>``
    per goal); the query's masks then only choose the relevant facts. Every fact of the
    task is a variable (the projection chooses the operators), so the text of a fact or an
    operator is written once per task and serves every search (``_Texts``); the body of a
    projection, θ and mode is kept for the next search.
    """
    n = len(query.observed)
    space = project(task, query.pos | query.neg, query.operators)
    embed = query.mode is ObservationMode.EMBED
    facts = len(task.facts)
    variables, operators = _body(task, space, query, tuple(alternatives))
    start = task.init if init is None else init
    out = [variables, 'begin_state']
    out += ['0' if start >> i & 1 else '1' for i in range(facts)]
    if n:
        out.append('0')
    if alternatives:
        out.append('1')
    out.append('end_state')
    goal = [(i, 0) for i in indices(query.pos)] + [(i, 1) for i in indices(query.neg)]
    if embed:
        goal.append((facts, n))
    if alternatives:
        goal = [(facts + (1 if n else 0), 0)]
    out += ['begin_goal', str(len(goal)), *(f'{v} {x}' for v, x in goal), 'end_goal',
            operators]
    return SasTask('\n'.join(out) + '\n', task.operators)


class _Texts:
    """The SAS+ text of a task's fact variables and of each operator (``o<index>``)."""

    def __init__(self, task: GroundTask) -> None:
        self.task = task
        self.index = {op: j for j, op in enumerate(task.operators)}
        self.facts: list[str] = []
        for i in range(len(task.facts)):
            name = _value_name(task, i)
            self.facts += ['begin_variable', f'var{i}', '-1', '2', f'Atom {name}',
                           f'NegatedAtom {name}', 'end_variable']
        self._ops: dict[int, str | None] = {}

    def operator(self, j: int) -> str | None:
        """Operator ``j``'s text (None: it changes nothing, which FD refuses)."""
        if j not in self._ops:
            prevail, effects = _conditions(self.task.operators[j])
            self._ops[j] = ('\n'.join(_operator(f'o{j}', prevail, effects,
                                                 self.task.operators[j].cost))
                            if effects else None)
        return self._ops[j]


BODIES_KEPT = 16
TEXTS_KEPT = 8
_TEXTS: IdentityCache[_Texts] = IdentityCache(TEXTS_KEPT)
_BODIES: IdentityCache[tuple[str, str]] = IdentityCache(BODIES_KEPT)


def _texts(task: GroundTask) -> _Texts:
    return _TEXTS.get_or_make(task, lambda: _Texts(task))


def _body(task: GroundTask, space: Space, query: Query,
          alternatives: tuple[tuple[int, int], ...]) -> tuple[str, str]:
    """(the variables, the operators and axioms) of a SAS+ task, cached."""
    key = (tuple(tuple(id(op) for op in ops) for ops in query.observed), query.mode,
           alternatives)  # the operators are the space's task's own
    found = _BODIES.get(space, key)
    if found is not None:
        return found
    texts = _texts(task)
    n = len(query.observed)
    facts = len(task.facts)
    embed = query.mode is ObservationMode.EMBED
    counter = facts
    reached = facts + (1 if n else 0)
    top = n if embed else n - 1  # the counter's largest value
    head = ['begin_version', '3', 'end_version', 'begin_metric', '1', 'end_metric',
            str(facts + (1 if n else 0) + (1 if alternatives else 0)), *texts.facts]
    if n:
        head += ['begin_variable', 'explained', '-1', str(top + 1),
                 *(f'Atom explained({k})' for k in range(top + 1)), 'end_variable']
    if alternatives:
        head += ['begin_variable', 'reached', '-1', '2', 'Atom reached()',
                 'NegatedAtom reached()', 'end_variable']
    head.append('0')  # no mutex groups
    advances: dict[int, set[int]] = {}
    for k, ops in enumerate(query.observed):
        for op in ops:
            advances.setdefault(texts.index[op], set()).add(k)
    body: list[str] = []
    count = 0
    for op in space.ops:
        j = texts.index[op]
        ks = advances.get(j)
        if not ks:
            text = texts.operator(j)
            if text is not None:
                body.append(text)
                count += 1
            continue
        prevail, effects = _conditions(op)
        for v in range(top + 1):
            if v in ks:
                if v == n - 1 and not embed:
                    continue  # the last match would embed θ
                extra_eff = [f'0 {counter} {v} {v + 1}']
                body += _operator(f'o{j} k{v}', prevail, effects + extra_eff, op.cost)
            elif effects:
                body += _operator(f'o{j} k{v}', [*prevail, f'{counter} {v}'], effects, op.cost)
            else:
                continue
            count += 1
    for g, (pos, neg) in enumerate(alternatives):
        prevail = [f'{i} 0' for i in indices(pos)] + [f'{i} 1' for i in indices(neg)]
        if embed:
            prevail.append(f'{counter} {n}')
        body += _operator(f'g{g}', prevail, [f'0 {reached} 1 0'], 0)
        count += 1
    operators = '\n'.join([str(count), *body, '0'])  # no axioms
    return _BODIES.put(space, ('\n'.join(head), operators), key)


def _conditions(op: Operator) -> tuple[list[str], list[str]]:
    """Prevail conditions and effects (``0 var pre post``) of an operator (var = fact)."""
    pre = {i: 0 for i in op.pre}
    pre.update({i: 1 for i in op.pre_neg})
    post = {i: 1 for i in op.delete}
    post.update({i: 0 for i in op.add})
    effects = []
    for i, value in sorted(post.items()):
        before = pre.get(i, -1)
        if before == value:
            continue  # a no-op effect stays a prevail condition
        pre.pop(i, None)
        effects.append(f'0 {i} {before} {value}')
    prevail = [f'{i} {value}' for i, value in sorted(pre.items())]
    return prevail, effects


def _operator(name: str, prevail: list[str], effects: list[str], cost: int) -> list[str]:
    return ['begin_operator', name, str(len(prevail)), *prevail, str(len(effects)), *effects,
            str(cost), 'end_operator']


def fd_search_any(task: GroundTask, goals: Sequence[Goal], observed: Sequence[ObservedLike],
                  mode: ObservationMode, *, init: State | None = None,
                  limits: SearchLimits = DEFAULT_LIMITS, heuristic: str = DEFAULT_HEURISTIC,
                  cap: float = INF) -> SearchResult:
    """One optimal plan reaching any of ``goals`` w.r.t. θ and mode (a disjunctive goal).

    Its cost is the least of the goals' optimal costs, and that of every goal its final
    state satisfies; unsolvable: none of them can be reached so. Goals that need no
    search (``compile_query``) are left out; none left: an unsolvable result.
    """
    queries = [q for q in (compile_query(task, g, observed, mode) for g in goals)
               if not isinstance(q, SearchResult)]
    if not queries:
        return SearchResult(INF, (), 0)
    joint = Query(union(q.pos for q in queries), union(q.neg for q in queries),
                  queries[0].mode, queries[0].observed)
    if len(queries) == 1:
        sas = sas_task(task, queries[0], init)
    else:
        sas = sas_task(task, joint, init, [(q.pos, q.neg) for q in queries])
    return run_downward(sas, limits.max_seconds, heuristic, cap, stop=limits.stop)


def greedy_search(task: GroundTask, goal: Goal, *, init: State | None = None,
                  seconds: float = 1.0) -> tuple[Operator, ...] | None:
    """A plan for ``goal`` from ``init`` by FD's greedy search (FD_GREEDY), or None.

    Not necessarily optimal: what the predictions fall back on when the optimal search ran
    out of time (``prediction.continuations``). None also when FD finds none in time.
    """
    query = compile_query(task, goal, (), ObservationMode.ANY)
    if isinstance(query, SearchResult):
        return None
    found = run_downward(sas_task(task, query, init), seconds,
                         search=FD_GREEDY.format(seconds=seconds))
    return found.plans[0] if found.plans else None


def check_heuristic(heuristic: str) -> str:
    """The heuristic must be one of HEURISTICS."""
    if heuristic not in HEURISTICS:
        raise RecognitionError(f'unknown Fast Downward heuristic {heuristic!r} '
                               f'(known: {", ".join(HEURISTICS)})')
    return heuristic


def fd_search(task: GroundTask, goal: Goal, observed: Sequence[ObservedLike] = (),
              mode: ObservationMode = ObservationMode.ANY, *, init: State | None = None,
              limits: SearchLimits = DEFAULT_LIMITS,
              heuristic: str = DEFAULT_HEURISTIC, cap: float = INF) -> SearchResult:
    """One optimal plan for ``goal`` w.r.t. θ and mode, by Fast Downward (as ``astar``).

    ``limits.max_seconds`` bounds the search (FD's ``max_time``, and the wall clock plus
    GRACE_SECONDS); ``limits.max_nodes`` does not apply; ``limits.stop`` interrupts it.
    ``heuristic``: a key of HEURISTICS; ``cap``: as ``astar``'s.
    """
    check_heuristic(heuristic)
    limits.check_stop()
    query = compile_query(task, goal, observed, mode)
    if isinstance(query, SearchResult):
        return query
    sas = sas_task(task, query, init)
    return run_downward(sas, limits.max_seconds, heuristic, cap, stop=limits.stop)


def run_downward(sas: SasTask, max_seconds: float, heuristic: str = DEFAULT_HEURISTIC,
                 cap: float = INF, search: str | None = None,
                 stop: threading.Event | None = None) -> SearchResult:
    """Run ``downward`` on a SAS+ task; the plan, a proof of unsolvability, or a bound.

    FD's progress lines are read as it runs: once an ``f = N`` layer with N >= ``cap``
    is reported, the cost is proven to be at least N and the search is stopped there
    (``capped``). ``search``: another FD search configuration (``greedy_search``);
    ``stop`` set while it runs: the process is killed, SearchInterruptedError.
    """
    binary = downward_binary()
    with tempfile.TemporaryDirectory(prefix='cohab-fd-') as tmp:
        plan_file = Path(tmp) / 'plan'
        task_file = Path(tmp) / 'output.sas'
        task_file.write_text(sas.text)
        build = min(PDB_SECONDS, max_seconds / 5)
        if search is None:
            search = FD_SEARCH.format(heuristic=HEURISTICS[check_heuristic(heuristic)].format(
                build=build), seconds=max_seconds)
        script = (f'ulimit -v {FD_MEMORY_MB * 1024} 2>/dev/null; '
                  f'exec "$0" --internal-plan-file "$1" --search "$2" < "$3" 2> "$4"')
        command = ['sh', '-c', script, str(binary), str(plan_file), search, str(task_file),
                   str(Path(tmp) / 'stderr')]
        done = _watched(command, tmp, max_seconds + GRACE_SECONDS, cap, stop)
        expanded = _expanded(done.stdout)
        if done.capped:
            return SearchResult(INF, (), expanded, complete=False, bound=done.bound,
                                capped=True)
        if done.returncode in _EXIT_LIMITS or done.returncode < 0:
            return SearchResult(INF, (), expanded, complete=False, bound=done.bound)
        if done.returncode == _EXIT_UNSOLVABLE:
            return SearchResult(INF, (), expanded)
        if done.returncode != _EXIT_PLAN or not plan_file.is_file():
            stderr = (Path(tmp) / 'stderr').read_bytes()
            raise RecognitionError(f'planner fd: Fast Downward failed (exit code '
                                   f'{done.returncode}): {_complaint(done.stdout, stderr)}')
        plan = _read_plan(plan_file.read_text(), sas.ops)
    return SearchResult(float(sum(op.cost for op in plan)), (plan,), expanded)


@dataclass
class _Run:
    """What a watched FD process did."""

    returncode: int
    stdout: bytes
    bound: float
    capped: bool = False


def _watched(command: list[str], cwd: str, wall_seconds: float, cap: float,
             stop: threading.Event | None = None) -> _Run:
    """Run FD, reading its progress; killed past ``wall_seconds`` or once f >= ``cap``.

    A watcher checks ``stop`` and the wall clock every POLL_SECONDS; ``stop`` set kills
    the process and raises SearchInterruptedError. The process is killed (and reaped)
    whatever ends the run.
    """
    proc = subprocess.Popen(command, cwd=cwd, stdin=subprocess.DEVNULL,
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    ended = threading.Event()
    stopped = threading.Event()

    def watch() -> None:
        deadline = time.monotonic() + wall_seconds
        while not ended.wait(POLL_SECONDS):
            if stop is not None and stop.is_set():
                stopped.set()
            if stopped.is_set() or time.monotonic() > deadline:
                _kill(proc)
                return

    watcher = threading.Thread(target=watch, name='cohab-fd-watch', daemon=True)
    watcher.start()
    lines: list[bytes] = []
    bound, capped = 0.0, False
    try:
        for line in proc.stdout:  # type: ignore[union-attr]
            lines.append(line)
            layer = _F_LAYER.search(line)
            if layer is not None:
                bound = max(bound, float(layer.group(1)))
                if bound >= cap:
                    capped = True
                    _kill(proc)
                    break
        proc.wait()
    finally:
        ended.set()
        _kill(proc)
        if proc.stdout is not None:
            proc.stdout.close()
    if stopped.is_set():
        raise SearchInterruptedError
    return _Run(proc.returncode, b''.join(lines), bound, capped)


def _kill(proc: subprocess.Popen) -> None:
    """Kill FD (and the shell that started it) if it still runs."""
    if proc.poll() is None:
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()


def _read_plan(text: str, ops: Sequence[Operator]) -> tuple[Operator, ...]:
    plan = []
    for line in text.splitlines():
        line = line.strip()
        if line.startswith('(o') and line.endswith(')'):  # (g<i>) reaches an alternative
            name = line[1:-1].split()[0]
            plan.append(ops[int(name[1:])])
    return tuple(plan)


def _complaint(stdout: bytes, stderr: bytes) -> str:
    """FD's last two lines of explanation (progress and memory lines left out)."""
    text = (stdout + b'\n' + stderr).decode(errors='replace')
    lines = [line.strip() for line in text.splitlines()
             if line.strip() and not line.startswith('[t=') and 'Peak memory' not in line]
    return '; '.join(lines[-2:]) or 'no output'


def _expanded(stdout: bytes) -> int:
    found = re.findall(rb'Expanded (\d+) state', stdout)
    return int(found[-1]) if found else 0


__all__ = ['DEFAULT_HEURISTIC', 'FD_SEARCH', 'HEURISTICS', 'SasTask', 'available',
           'check_heuristic', 'downward_binary', 'fd_search', 'fd_search_any', 'greedy_search',
           'run_downward', 'sas_task']
