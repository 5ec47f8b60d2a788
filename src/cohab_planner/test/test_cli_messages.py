"""``plan`` messages: a command-line weight is blamed on the command line; Ctrl-C is one line.

Ctrl-C is SIGINT to the process group (what a terminal sends) of a ``plan`` on a generated
200-room building, sent once its progress says that it predicts the human's plans, or that
CP-SAT searches (about 2 s of the solve are left then).
"""

from __future__ import annotations

import os
import select
import signal
import subprocess
import sys
import time

import pytest
from cohab_core.building import BuildingSpec, generate, write
from cohab_planner.cli import main

from .conftest import USAR

HANG_GUARD = 60.0


@pytest.mark.parametrize(('args', 'message'), [
    (['--k1', 'inf'], '--k1 inf: weight k1 = inf must be a number in [0, 1e+06]'),
    (['--k1', '-1', '--k2', '3'], '--k1 -1: weight k1 = -1.0 must be a number in'),
    (['--epsilon', '2'], '--epsilon 2: epsilon = 2.0 must be in [0, 1]'),
])
def test_a_bad_weight_is_blamed_on_the_command_line(capsys, args, message):
    assert main([str(USAR), *args]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f'plan: error: {message}') and err.count('\n') == 1
    assert 'scenario.yaml' not in err


def read_until(proc: subprocess.Popen, stage: str, timeout: float) -> str:
    """What ``proc`` wrote on stderr up to the line that says it started ``stage``."""
    seen, deadline = '', time.monotonic() + timeout
    while f': {stage}' not in seen:
        left = deadline - time.monotonic()
        assert left > 0, f'plan did not reach {stage!r}: {seen}'
        if select.select([proc.stderr], [], [], min(left, 0.5))[0]:
            line = proc.stderr.readline()
            assert line, f'plan ended before {stage!r}: {seen}'
            seen += line
    return seen


@pytest.mark.parametrize('stage', ['predicting the plans of goal', 'solving'])
def test_ctrl_c_is_one_line_and_status_130(tmp_path, stage):
    """Ctrl-C while plan predicts (Python searches) and while CP-SAT searches."""
    spec = BuildingSpec(rooms=200, resources=10, humans=1, seed=1)
    scenario = write(generate(spec), tmp_path / spec.name)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in sys.path if p))
    proc = subprocess.Popen([sys.executable, '-m', 'cohab_planner.cli', str(scenario)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
                            start_new_session=True)
    try:
        seen = read_until(proc, stage, HANG_GUARD)
        assert proc.poll() is None, proc.communicate()
        os.killpg(proc.pid, signal.SIGINT)
        out, rest = proc.communicate(timeout=HANG_GUARD)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.communicate()
    err = seen + rest
    assert proc.returncode == 130, err
    # the stages said so far (cohab_recognition.progress), then one line, no traceback
    assert err.endswith('plan: interrupted\n') and 'Traceback' not in err and out == ''
    assert all(line.startswith('plan: ') for line in err.splitlines()), err
