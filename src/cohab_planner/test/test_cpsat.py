"""``cpsat``: no search touches SIGINT; on the main thread a Ctrl-C halts the search at once.

Each case runs in a child process (a SIGINT at its default action would end pytest too).
"""

from __future__ import annotations

import os
import subprocess
import sys
import time

PROGRAM = r'''
import os, signal, sys, time
from ortools.sat.python import cp_model
from cohab_planner.cpsat import new_solver

def hard_model(n):
    """A Golomb ruler of n marks, shortest: minutes to prove optimal for n = 12."""
    model = cp_model.CpModel()
    marks = [model.new_int_var(0, n * n, f'm{i}') for i in range(n)]
    model.add(marks[0] == 0)
    for a, b in zip(marks, marks[1:]):
        model.add(a < b)
    diffs = [marks[j] - marks[i] for i in range(n) for j in range(i + 1, n)]
    model.add_all_different(diffs)
    model.minimize(marks[-1])
    return model

solver = new_solver()
solver.parameters.num_workers = 1
if sys.argv[1] == 'after':
    model = cp_model.CpModel()
    model.maximize(model.new_int_var(0, 10, 'x'))
    solver.solve(model)
    try:
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(5)
        print('no KeyboardInterrupt')
    except KeyboardInterrupt:
        print('KeyboardInterrupt after the search')
else:
    solver.parameters.max_time_in_seconds = 120.0
    model = hard_model(12)
    print('searching', flush=True)
    start = time.monotonic()
    try:
        solver.solve(model)
        print('search ended without KeyboardInterrupt')
    except KeyboardInterrupt:
        print(f'KeyboardInterrupt during the search after {time.monotonic() - start:.1f} s')
'''
GUARD = 60.0
"""Seconds the child may take: a hang guard well above the time it needs."""


def run(case: str, signal_after: float | None = None) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in sys.path if p))
    proc = subprocess.Popen([sys.executable, '-c', PROGRAM, case], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env)
    try:
        if signal_after is not None:
            assert proc.stdout.readline() == 'searching\n'
            time.sleep(signal_after)  # the search is under way (the model is built at once)
            proc.send_signal(2)
        out, err = proc.communicate(timeout=GUARD)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    return subprocess.CompletedProcess(proc.args, proc.returncode, out, err)


def test_sigint_after_a_search_still_reaches_python():
    """OR-tools' own handler left SIGINT at its default action after each search (exit -2)."""
    done = run('after')
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == 'KeyboardInterrupt after the search'


def test_ctrl_c_halts_a_search_of_the_main_thread():
    done = run('during', signal_after=1.0)
    assert done.returncode == 0, done.stderr
    words = done.stdout.split()
    assert done.stdout.startswith('KeyboardInterrupt during the search'), done.stdout
    assert float(words[-2]) < 30.0  # halted, not run to its 120 s limit
