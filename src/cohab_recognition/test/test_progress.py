"""Progress lines of long work: silent at first, then one line per stage, reminders."""

from __future__ import annotations

import io
import time

from cohab_recognition.progress import Progress


def test_quick_work_is_silent():
    out = io.StringIO()
    with Progress('plan', out, after=60.0) as progress:
        progress('loading usar')
        progress('solving')
    assert out.getvalue() == ''


def test_long_work_prints_each_stage_and_reminds():
    out = io.StringIO()
    with Progress('plan', out, after=0.0, every=0.05) as progress:
        progress('human1: predicting the plans of goal 1 of 4')
        time.sleep(1.3)  # the reminder thread wakes at most once a second
        progress('solving')
    lines = out.getvalue().splitlines()
    assert lines[0].startswith('plan: human1: predicting the plans of goal 1 of 4 (')
    assert any(line.startswith('plan: still human1: predicting') for line in lines)
    assert lines[-1].startswith('plan: solving (') and lines[-1].endswith(' s)')


def test_a_stage_started_early_is_shown_once_the_wait_is_over():
    out = io.StringIO()
    with Progress('recognize', out, after=0.2, every=100.0) as progress:
        progress('loading x')
        time.sleep(1.3)
    assert out.getvalue().splitlines() == [out.getvalue().splitlines()[0]]
    assert out.getvalue().startswith('recognize: loading x (')
