"""``plan`` messages: a command-line weight is blamed on the command line; Ctrl-C is one line.

Ctrl-C is SIGINT to the process group (what a terminal sends) of a ``plan`` busy predicting
the profiles of a generated 200-room building (minutes of searches).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from cohab_core.building import BuildingSpec, generate, write
from cohab_planner.cli import main

from .conftest import USAR

BUSY_CPU = 3.0
"""CPU seconds (its searches included) past which ``plan`` is busy with the building."""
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


def group_cpu(pgid: int) -> float:
    """CPU seconds of the processes of a group, with the children they have reaped."""
    total = 0.0
    for stat in Path('/proc').glob('[0-9]*/stat'):
        try:
            fields = stat.read_text().rsplit(')', 1)[1].split()
        except (OSError, IndexError):
            continue
        if int(fields[2]) == pgid:
            total += sum(int(f) for f in fields[11:15]) / os.sysconf('SC_CLK_TCK')
    return total


def test_ctrl_c_is_one_line_and_status_130(tmp_path):
    spec = BuildingSpec(rooms=200, resources=10, humans=1, seed=1)
    scenario = write(generate(spec), tmp_path / spec.name)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in sys.path if p))
    proc = subprocess.Popen([sys.executable, '-m', 'cohab_planner.cli', str(scenario)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
                            start_new_session=True)
    try:
        deadline = time.monotonic() + HANG_GUARD
        while group_cpu(proc.pid) < BUSY_CPU and proc.poll() is None:
            assert time.monotonic() < deadline, 'plan did not get busy'
            time.sleep(0.1)
        assert proc.poll() is None, proc.communicate()
        os.killpg(proc.pid, signal.SIGINT)
        out, err = proc.communicate(timeout=HANG_GUARD)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.communicate()
    assert proc.returncode == 130, err
    # the stages said so far (cohab_recognition.progress), then one line, no traceback
    assert err.endswith('plan: interrupted\n') and 'Traceback' not in err and out == ''
    assert all(line.startswith('plan: ') for line in err.splitlines()), err
