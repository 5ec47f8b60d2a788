"""scripts/make_suite.py writes loadable instances; bench/recognition_suite.py reads them."""

from __future__ import annotations

import subprocess
import sys
import tarfile
from pathlib import Path

from cohab_core.search import ObservationMode, astar
from cohab_recognition.benchmark import load_instance
from cohab_recognition.compile import observation_operators

ROOT = Path(__file__).resolve().parents[3]


def run(script: str, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(ROOT / script), *args], capture_output=True,
                          text=True, timeout=600, check=False)


def test_made_instances_sample_an_optimal_plan(tmp_path):
    """θ has round(L % × C*) actions of an optimal plan for the real goal (unit costs)."""
    out = tmp_path / 'suite'
    done = run('scripts/make_suite.py', str(out), '--worlds', '1', '--reals', '1', '--psi', '4',
               '--levels', '50,100')
    assert done.returncode == 0, done.stderr
    folders = sorted(p.parent for p in out.rglob('obs.dat'))
    assert len(folders) == 4 and {f.parts[-3] for f in folders} == {'grid', 'blocks'}
    for folder in folders:
        inst = load_instance(folder)
        assert len(inst.hypotheses) == 4 and inst.real_goal is not None
        best = astar(inst.task, inst.real_goal).cost
        level = int(folder.parts[-2])
        assert len(inst.observations) == max(1, round(level / 100 * best))
        observed = observation_operators(inst.task, inst.observations)
        assert astar(inst.task, inst.real_goal, observed, ObservationMode.EMBED).cost == best


def test_suite_bench_reads_folders_and_archives(gr_dir, tmp_path):
    """A folder and a .tar.bz2 of the same instance: two problems of one domain, no failure."""
    root = tmp_path / 'bench'
    (root / 'usar' / '5').mkdir(parents=True)
    source = gr_dir / 'p02_psi3_obs2'
    folder = root / 'usar' / '5' / 'p02'
    folder.mkdir()
    for f in source.iterdir():
        (folder / f.name).write_bytes(f.read_bytes())
    with tarfile.open(root / 'usar' / '5' / 'p02_obs_5_1.tar.bz2', 'w:bz2',
                      dereference=True) as tar:
        for f in sorted(source.iterdir()):
            tar.add(f, arcname=f.name)
    done = run('bench/recognition_suite.py', str(root), '--planner', 'internal', '--by-level')
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    usar = next(line for line in lines if line.startswith('usar '))
    total = next(line for line in lines if line.startswith('all '))
    assert usar.split()[1] == '2' and total.split()[1] == '2'
    assert total.split()[-3:] == ['0', '0', '0'], done.stderr  # no failure, unknown, bounded
    assert any(line.strip().startswith('5 %') for line in lines)
    empty = run('bench/recognition_suite.py', str(tmp_path / 'nothing'))
    assert empty.returncode == 2 and 'no benchmark instance' in empty.stderr
