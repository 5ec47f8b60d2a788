"""``./cohab recognize DIR [--strict]`` on a benchmark-format folder whose domain has a quirk."""

from __future__ import annotations

import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]
FOLDER = Path(__file__).parent / 'data' / 'quirks' / 'block-words'
WHERE = f'{FOLDER / "domain.pddl"}:9:'


def _recognize(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([str(ROOT / 'cohab'), 'recognize', str(FOLDER), *args],
                          capture_output=True, text=True, timeout=300)


def test_recognize_warns_and_runs_then_strict_refuses():
    run = _recognize('--json')
    assert run.returncode == 0, run.stderr
    assert run.stderr.splitlines() == [
        f"{WHERE} warning: '-block': type written against its dash; read as '- block'"]
    assert '"real_goal_rank": 1' in run.stdout
    strict = _recognize('--strict')
    assert strict.returncode == 2 and strict.stdout == ''
    assert strict.stderr.splitlines() == [
        f"recognize: {WHERE} '-block': type written against its dash (strict mode)"]
