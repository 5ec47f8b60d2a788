"""``SearchLimits.stop`` interrupts searches on every backend, and kills what they started.

A set stop ends a search at its first check (SearchInterruptedError, nothing returned), so a node
shutting down never waits for one; a running Fast Downward search is killed. The node-level
checks (a signal in the middle of an update, worker processes included) are in
cohab_bringup's test_shutdown.py.
"""

from __future__ import annotations

import os
import threading
from pathlib import Path

import pytest
from cohab_belief.belief import HumanBelief, load_beliefs
from cohab_core.building import BuildingSpec, generate, write
from cohab_core.human import Observation
from cohab_core.scenario import load_scenario
from cohab_core.search import SearchInterruptedError, SearchLimits
from cohab_recognition.costs import plan_search
from cohab_recognition.pipeline import RecognitionSettings, scenario_pipelines

from cohab_recognition import fd

HANG_GUARD = 30.0
"""Seconds before a search that ignores its stop is called hung (an FD search here runs
for minutes)."""


def stopped() -> SearchLimits:
    event = threading.Event()
    event.set()
    return SearchLimits(stop=event)


@pytest.fixture(scope='module')
def building(tmp_path_factory) -> HumanBelief:
    """The human of a generated 200-room building: FD's C* searches take minutes there."""
    spec = BuildingSpec(rooms=200, resources=10, humans=1, seed=1)
    path = write(generate(spec), Path(tmp_path_factory.mktemp('building')) / spec.name)
    return load_beliefs(load_scenario(path))['human1']


@pytest.mark.parametrize('planner', ['internal', 'auto', 'fd'])
def test_a_set_stop_ends_every_backend_at_once(usar_belief, planner):
    if planner != 'internal' and not fd.available():
        pytest.skip('no Fast Downward binary')
    with pytest.raises(SearchInterruptedError):
        plan_search(usar_belief.task, usar_belief.task.goal, planner=planner, limits=stopped())


def test_a_stopped_pipeline_gives_no_output(usar_belief):
    event = threading.Event()
    pipeline = scenario_pipelines(load_scenario('usar'), RecognitionSettings(),
                                  stop=event)['commander']
    assert pipeline.run(usar_belief.hypotheses, []).posterior  # runs while not set
    event.set()
    with pytest.raises(SearchInterruptedError):  # the searches of a new observation
        pipeline.run(usar_belief.hypotheses,
                     [Observation('commander', 'move', ('commander', 'room8', 'room5'), 1)])


def downward_children() -> list[int]:
    """Pids of this process's Fast Downward children."""
    found = []
    for stat in Path('/proc').glob('[0-9]*/stat'):
        try:
            fields = stat.read_text().rsplit(')', 1)[1].split()
            cmdline = (stat.parent / 'cmdline').read_bytes()
        except (OSError, IndexError):
            continue
        if int(fields[1]) == os.getpid() and b'downward' in cmdline and fields[0] != 'Z':
            found.append(int(stat.parent.name))
    return found


def test_a_running_fd_search_is_killed(building):
    if not fd.available():
        pytest.skip('no Fast Downward binary')
    event = threading.Event()
    raised: list[BaseException] = []

    def search() -> None:
        try:
            fd.fd_search(building.task, building.task.goal,
                         limits=SearchLimits(max_seconds=600.0, stop=event))
        except BaseException as err:  # noqa: BLE001 - handed to the test thread
            raised.append(err)

    thread = threading.Thread(target=search)
    thread.start()
    try:
        for _ in range(int(HANG_GUARD * 10)):
            if downward_children() or not thread.is_alive():
                break
            thread.join(0.1)
        assert downward_children(), 'Fast Downward did not start'
    finally:
        event.set()
        thread.join(HANG_GUARD)
    assert not thread.is_alive()
    assert len(raised) == 1 and isinstance(raised[0], SearchInterruptedError)
    assert not downward_children()
