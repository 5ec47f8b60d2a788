"""Generated command lines into the cohab CLIs, in-process (property-based, hypothesis).

``main(argv)`` of ``belief``, ``recognize``, ``plan`` and ``eval``, and the argument parsing of
``sim`` and ``graph`` (``parse_args``; ``sim``'s ``episode_specs`` too, which reads the scenario
without starting ROS), get argument lists drawn from each CLI's own options with hostile
values (NaN, ±inf, 1e999, huge and negative numbers, Unicode digits, empty, NUL, 300-byte
names) and hostile files (missing, a folder, not UTF-8, /dev/null, malformed), the valid
scenario or instance one time in ten. Every case ends with exit code 0, 1 or 2 (returned
or via SystemExit), nothing on stderr looks like a traceback, and no case runs past
``HANG_SECONDS`` (a signal alarm). What could run long is kept short: plan time limits of
at most 1 s or refused values, horizons of at most 12, ``eval`` on folders that fail
before any run, no valid ``--plot`` (drawing takes seconds). Derandomised, no example
database.
"""

from __future__ import annotations

import contextlib
import io
import math
import os
import re
import shutil
import signal
from collections.abc import Callable, Iterator

import pytest
from cohab_core.scenario import resolve
from hypothesis import HealthCheck, event, example, given, settings
from hypothesis import strategies as st

from cohab_belief import cli as belief_cli
from cohab_bringup import graph, sim
from cohab_eval import cli as eval_cli
from cohab_planner import cli as plan_cli
from cohab_recognition import cli as recognize_cli

HANG_SECONDS = 60
"""A case still running after this long is a hang (far above the slowest valid case)."""
FUZZ = settings(deadline=None,  # the number of examples: the profile (conftest.py)
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                       HealthCheck.function_scoped_fixture])
USAR = resolve('usar').parent
INSTANCE = USAR.parent / 'usar_gr' / 'p01_psi2_obs1'
LONG = 'x' * 300
"""A file name longer than NAME_MAX (255 bytes)."""

NUMBERS = ['0', '1', '-1', '2', '12', '200', '201', '1000000', '4294967296', '1e999', 'inf',
           '-inf', 'nan', '-nan', '1e-320', '0.01', '0.5', '1_0', '٣', ' 5 ', '0x10', '',
           'x', '5e', '9' * 40, '-0']
TEXTS = ['', ' ', '\x00', 'a\x00b', '\n', '\t', LONG, 'ä', 'İ', '\u2028', '\x1b[2J', '-',
         '--', '-h', '(', '()', 'usar', 'commander', 'robot', 'mk9', '%s', '{0}', '*', '..']
PATHS = ['{missing}', '{folder}', '{not_utf8}', '{empty}', '{bad_yaml}', '/dev/null', '/',
         '{long}', '{nul}', '{nul}/x', '{missing}/x', '{usar}/domain.pddl']
"""Files that cannot be what a CLI asks for; '{name}' is a path of the ``files`` fixture."""
JUNK_FLAGS = ['--nosuch', '-x', '--json=1', '--', '-', '---', '--HELP', '-' + 'x' * 50]


def mostly(usual: st.SearchStrategy, rare: st.SearchStrategy,
           one_in: int = 10) -> st.SearchStrategy:
    """``rare`` once in ``one_in`` draws, else ``usual`` (one_of would weigh their branches)."""
    return st.tuples(st.integers(0, one_in - 1), usual, rare).map(
        lambda t: t[2] if t[0] == 0 else t[1])


def options(table: dict[str, st.SearchStrategy]) -> st.SearchStrategy[list[str]]:
    """Zero to four options of ``table`` (flag -> its values; None: a switch), or junk."""
    flags = sorted(table)
    one = st.one_of(
        st.sampled_from(flags).flatmap(
            lambda f: st.just([f]) if table[f] is None else table[f].map(lambda v: [f, v])),
        st.sampled_from(JUNK_FLAGS).map(lambda f: [f]),
        st.sampled_from(TEXTS).map(lambda t: [t]))
    return st.lists(one, max_size=4).map(lambda parts: [a for part in parts for a in part])


ANY = st.sampled_from(TEXTS + NUMBERS)
NUMBER = st.one_of(st.sampled_from(NUMBERS), ANY)
PATH = st.one_of(st.sampled_from(PATHS), ANY)


# -- running a CLI ------------------------------------------------------------------------------
class HangError(Exception):
    """A case ran longer than HANG_SECONDS."""


@contextlib.contextmanager
def hang_guard() -> Iterator[None]:
    def alarm(signum: int, frame: object) -> None:
        raise HangError(f'still running after {HANG_SECONDS} s')
    previous = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, HANG_SECONDS)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def run(main: Callable, argv: list[str]) -> tuple[object, str, str]:
    """``main(argv)`` in-process: (exit code or result, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err), hang_guard():
        try:
            result = main(argv)
        except SystemExit as exit_:
            result = 0 if exit_.code is None else exit_.code
    return result, out.getvalue(), err.getvalue()


def exits_cleanly(main: Callable, argv: list[str], files: dict[str, str]) -> int:
    """Run a CLI on ``argv`` (placeholders filled): exit 0, 1 or 2, no traceback.

    Returns the exit code.
    """
    argv = [PLACEHOLDER.sub(lambda m: files.get(m.group(1), m.group(0)), a) for a in argv]
    code, _, err = run(main, argv)
    assert code in (0, 1, 2), (code, err[-500:])
    assert 'Traceback' not in err, err[-2000:]
    event(f'exit {code}')
    return code


PLACEHOLDER = re.compile(r'\{(\w+)\}')
"""``{name}`` in an argument: the path ``name`` of the ``files`` fixture."""


@pytest.fixture(scope='module')
def files(tmp_path_factory) -> Iterator[dict[str, str]]:
    """The files the CLIs are given: a copy of usar and of an instance, and broken ones.

    The tests run in that folder, so a relative name a CLI might write to lands there.
    """
    root = tmp_path_factory.mktemp('cli')
    here = os.getcwd()
    os.chdir(root)
    shutil.copytree(USAR, root / 'usar')
    shutil.copytree(INSTANCE, root / 'instance')
    (root / 'folder').mkdir()
    (root / 'not_utf8.yaml').write_bytes(b'name: \xff\xfe\n')
    (root / 'empty.yaml').write_bytes(b'')
    (root / 'bad.yaml').write_text('humans: [agent: {\n')
    (root / 'obs.dat').write_text('(move commander room8 room5)\n(move commander room5 hall5)\n')
    (root / 'profiles.yaml').write_text(
        'origin_step: 0\nprofiles:\n- {resource: mk1, kind: usage, source_agent: commander, '
        'values: [0, 0, 0, 1, 1, 0]}\n- {resource: mk1, kind: fluent, fluent: (at mk1 room2), '
        'source_agent: commander, values: [1, 1, 1, 0, 0, 0]}\n')
    yield {'missing': str(root / 'missing'), 'folder': str(root / 'folder'),
            'not_utf8': str(root / 'not_utf8.yaml'), 'empty': str(root / 'empty.yaml'),
            'bad_yaml': str(root / 'bad.yaml'), 'long': str(root / LONG),
            'nul': str(root / 'a\x00b'), 'usar': str(root / 'usar'),
            'instance': str(root / 'instance'), 'obs': str(root / 'obs.dat'),
            'profiles': str(root / 'profiles.yaml'), 'out': str(root / 'missing' / 'out'),
            'plot': str(root / 'missing' / 'plot.png')}
    os.chdir(here)


# -- belief -----------------------------------------------------------------------------------
OBSERVATIONS = st.sampled_from(['(move commander room8 room5)', '(MOVE Commander ROOM8 room5)',
                                'move commander room8 room5', '(move commander room8)',
                                '(fly commander)', '(move robot room1 hall1)', '((', '',
                                '(move commander room8 room5) (x)', LONG, '\x00'])
BELIEF = options({'--agent': st.one_of(st.sampled_from(['commander', 'Commander', 'robot',
                                                        'medic', '']), ANY),
                  '--observe': st.one_of(OBSERVATIONS, ANY),
                  '--obs-file': st.one_of(st.just('{obs}'), PATH), '--json': None})


@FUZZ
@given(scenario=mostly(PATH, st.sampled_from(['{usar}', '{usar}/scenario.yaml'])),
       rest=BELIEF)
@example(scenario='{usar}', rest=['--observe', '(move commander room8 room5)', '--json'])
@example(scenario='{usar}', rest=['--obs-file', '{obs}', '--agent', 'commander'])
def test_belief_cli(files, scenario, rest):
    exits_cleanly(belief_cli.main, [scenario, *rest], files)


# -- recognize --------------------------------------------------------------------------------
RECOGNIZE = options({'--method': st.one_of(st.sampled_from(['exact', 'fast', 'landmarks']), ANY),
                     '--beta': NUMBER, '--max-plans': NUMBER, '--json': None,
                     '--likelihood': st.one_of(st.sampled_from(['spread', 'goal', 'length']),
                                               ANY),
                     '--plot': st.one_of(st.sampled_from(['{plot}', '{folder}', '{long}.png',
                                                          '{nul}.png']), ANY),
                     '--time-limit': st.sampled_from(['0.05', '1', '0', '-1', 'nan', 'inf',
                                                      '1e9', 'x']),
                     '--tolerance': st.sampled_from(['0', '1e-3', '0.5', '-1', 'nan', 'x'])})


def no_valid_plot(argv: list[str]) -> bool:
    """Whether ``argv`` draws no figure (a valid --plot takes seconds: left to test_cli.py)."""
    return all(argv[i] != '--plot' or argv[i + 1] in ('{plot}', '{folder}', '{long}.png',
                                                      '{nul}.png')
               for i in range(len(argv) - 1)) and (not argv or argv[-1] != '--plot')


@FUZZ
@given(folder=mostly(PATH, st.just('{instance}')), rest=RECOGNIZE.filter(no_valid_plot))
@example(folder='{instance}', rest=['--json', '--beta', '1e999'])
@example(folder='{instance}', rest=['--max-plans', '0', '--method', 'fast'])
def test_recognize_cli(files, folder, rest):
    exits_cleanly(recognize_cli.main, [folder, *rest], files)


# -- plan -------------------------------------------------------------------------------------
WEIGHT_FLAGS = ['--k1', '--k2', '--k3', '--k4', '--epsilon', '--demand_cost']
PLAN = options({'--behaviour': st.one_of(st.sampled_from(['compromise', 'opportunism',
                                                          'negotiation', 'custom']), ANY),
                '--horizon': st.sampled_from(['1', '2', '12', '0', '-1', '201', '1000000',
                                              '4294967295', '٣', 'x', '', '1.5']),
                '--profiles': st.one_of(st.just('{profiles}'), PATH),
                '--encoding': st.one_of(st.sampled_from(['auto', 'factored', 'stategraph']),
                                        ANY),
                '--time-limit': st.sampled_from(['0.05', '0.5', '1', '0', '-1', 'nan', '-inf',
                                                 'x', '']),
                '--workers': st.sampled_from(['1', '2', '0', '-1', 'x', '1.5']),
                '--json': None, **{f: NUMBER for f in WEIGHT_FLAGS}})
"""Horizons of at most 12 and time limits of at most 1 s among the valid values."""


@FUZZ
@given(scenario=mostly(PATH, st.sampled_from(['{usar}', '{usar}/scenario.yaml'])), rest=PLAN)
@example(scenario='{usar}', rest=['--k2', '1e13', '--time-limit', '0.5'])
@example(scenario='{usar}', rest=['--k1', 'inf'])
@example(scenario='{usar}', rest=['--profiles', '{profiles}', '--horizon', '12', '--json'])
def test_plan_cli(files, scenario, rest):
    if '--time-limit' not in rest:
        rest = [*rest, '--time-limit', '1']  # the default is 10 s
    exits_cleanly(plan_cli.main, [scenario, *rest], files)


# -- eval -------------------------------------------------------------------------------------
DIRS = st.sampled_from(['{missing}', '{folder}', '{not_utf8}', '{long}', '{nul}', '/dev/null',
                        '{usar}', '{instance}', 'x'])
"""Instance folders a run refuses before it starts (none holds an instance set)."""
ROBOTS = mostly(st.sampled_from(['{missing}', '{long}', '{nul}', '{not_utf8}', '{folder}', 'x']),
                st.sampled_from(['{usar}', 'usar']), one_in=50)
"""The robot side, which a run reads first: a valid one takes a second or two, so rarely."""
GENERATE = options({'--seed': NUMBER, '--medkits': NUMBER})
RUN = options({'--out': st.sampled_from(['{out}', '{folder}', '{not_utf8}', '{long}', '{nul}']),
               '--protocol': st.one_of(
    st.sampled_from(['live', 'paper', 'closed', 'both', 'all']), ANY),
    '--quick': None, '--jobs': NUMBER, '--seed': NUMBER})


@FUZZ
@given(argv=st.one_of(
    st.tuples(st.just('generate'), st.sampled_from(['{not_utf8}', '{long}/x', '{nul}',
                                                    '/dev/null/x', '/proc/x']), GENERATE),
    st.tuples(st.just('run'), DIRS, st.tuples(RUN, ROBOTS).map(
        lambda t: [*t[0], '--robot', t[1]])),
    st.tuples(st.sampled_from(['', '-h', '--help', 'x', 'Run', 'generate=1']), ANY, GENERATE)))
def test_eval_cli(files, argv):
    command, target, rest = argv
    exits_cleanly(eval_cli.main, [command, target, *rest], files)


# -- sim and graph: argument parsing only (no ROS) --------------------------------------------
RUNNER = {'--params': st.one_of(st.sampled_from(['{usar}/scenario.yaml']), PATH),
          '-p': st.one_of(st.sampled_from(['beta:=10', 'behaviour:=x', 'scenario:={usar}',
                                           'x', ':=', 'horizon:=1e999']), ANY),
          '--timeout': NUMBER, '--wait': NUMBER, '--log': PATH, '--log-level': ANY,
          '--no-viz': None}
SIM = options({**RUNNER, '--behaviour': st.one_of(st.sampled_from(
    ['compromise', 'negotiation', 'custom']), ANY), '--real-goal': ANY,
    '--accept': st.one_of(st.sampled_from(['yes', 'no', '0.5', 'nan', '2', 'YES ']), ANY),
    '--seed': NUMBER, '--steps': NUMBER, '--step-period': NUMBER, '--faults': ANY,
    '--json': None, '--plot': PATH})
GRAPH = options({**RUNNER, '--agents': st.one_of(st.sampled_from(['commander', 'a,b', ',']),
                                                 ANY),
                 '--print': None, '--exit-after-plans': NUMBER, '--respawn': None})


def parsed_sanely(args: object) -> None:
    """A parse that returned: the numbers a runner waits on are finite and in range."""
    for name in ('timeout', 'wait', 'step_period'):
        value = getattr(args, name, 0.0)
        assert math.isfinite(value) and value >= 0, f'--{name.replace("_", "-")} {value!r}'


def parse_only(parse: Callable, specs: Callable | None = None) -> Callable:
    def main(argv: list[str]) -> int:
        args = parse(argv)
        parsed_sanely(args)
        if specs is not None:
            try:
                specs(args)
            except ValueError as err:  # episode_specs' documented refusal: run_command exits 2
                assert '\n' not in str(err), str(err)[:300]
                return 2
        return 0
    return main


@FUZZ
@given(scenario=mostly(PATH, st.sampled_from(['usar', '{usar}'])), rest=SIM)
def test_sim_arguments(files, scenario, rest):
    exits_cleanly(parse_only(sim.parse_args, sim.episode_specs), [scenario, *rest], files)


@FUZZ
@given(scenario=mostly(PATH, st.sampled_from(['usar', '{usar}'])), rest=GRAPH)
def test_graph_arguments(files, scenario, rest):
    exits_cleanly(parse_only(graph.parse_args), [scenario, *rest], files)


# -- what the fuzzing found: one regression test each --------------------------------------------
def sim_specs(argv: list[str]) -> int:
    return parse_only(sim.parse_args, sim.episode_specs)(argv)


def graph_parse(argv: list[str]) -> int:
    return parse_only(graph.parse_args)(argv)


def found(main: Callable, argv: list[str], where: str) -> object:
    """A case the fuzzing found: where the exception escaped before it was fixed."""
    return pytest.param(main, argv, where, id=where.split(':')[0] + ' ' + ' '.join(argv[:2]))


FOUND = [
    found(belief_cli.main, ['{long}'], 'cohab_core/scenario.py: resolve: path.is_dir()'),
    found(belief_cli.main, ['{usar}', '--obs-file', '{nul}'],
          'cohab_belief/cli.py: main catches OSError only; textfile.read_text raises ValueError'),
    found(recognize_cli.main, ['{long}'], 'cohab_recognition/benchmark.py: load_instance: '
                                          'folder.is_dir()'),
    found(recognize_cli.main, ['{instance}', '--plot', '{folder}/' + LONG + '.png'],
          'cohab_viz/plots.py: plot_path_problem: target.is_dir()'),
    found(recognize_cli.main, ['{instance}', '--plot', '{nul}.png'],
          'cohab_recognition/cli.py: main: plot() is guarded for OSError only (savefig)'),
    found(plan_cli.main, ['{usar}', '--profiles', '{nul}'],
          'cohab_planner/cli.py: main catches CohabError and OSError; read_profiles raises '
          'ValueError'),
    found(eval_cli.main, ['generate', '{nul}'],
          'cohab_eval/instances.py: prepare: out.mkdir(); cli.main catches CohabError, OSError'),
    found(sim_specs, ['{long}'], 'cohab_bringup/sim.py: episode_specs expects ValueError; '
                                 'load_scenario raises OSError (scenario.resolve)'),
    found(sim_specs, ['usar', '--params', '{long}'],
          'cohab_bringup/graph.py: check_graph_arguments: args.params.is_file()'),
]
"""Bad paths that escaped as exceptions: (CLI, argv, where it escaped), now one-line errors."""


@pytest.mark.parametrize(('main', 'argv', 'where'), FOUND)
def test_found_bad_paths_exit_cleanly(files, main, argv, where):
    argv = [PLACEHOLDER.sub(lambda m: files[m.group(1)], a) for a in argv]
    code, _, err = run(main, argv)
    assert code == 2 and 'Traceback' not in err


@pytest.mark.parametrize('parse', [sim.parse_args, graph.parse_args])
@pytest.mark.parametrize('option', ['--timeout', '--wait'])
def test_nan_waits_are_refused(parse, option):
    with pytest.raises(SystemExit) as info, contextlib.redirect_stderr(io.StringIO()):
        parse(['usar', option, 'nan'])
    assert info.value.code == 2
