"""load_agent: one reader of an agent's files, shared by contents, warnings still reported."""

from __future__ import annotations

import shutil

from cohab_core.names import load_agent, load_agent_task
from cohab_core.quirks import reading
from cohab_core.scenario import load_scenario
from cohab_testing.fixtures import USAR


def _copy(tmp_path):
    folder = tmp_path / 'usar'
    shutil.copytree(USAR, folder)
    return folder


def test_the_same_files_share_one_reading_and_one_grounding(tmp_path):
    scenario = load_scenario(_copy(tmp_path))
    first = load_agent(scenario.humans[0])
    again = load_agent(scenario.humans[0], scenario)
    assert again is first and again.task is first.task
    assert load_agent_task(scenario, scenario.humans[0]) is first.task
    assert load_agent(scenario.robot).domain is first.domain  # one domain file, read once
    assert load_agent(scenario.robot).task is not first.task


def test_an_edited_file_is_read_again(tmp_path):
    folder = _copy(tmp_path)
    scenario = load_scenario(folder)
    before = load_agent(scenario.humans[0]).task
    problem = folder / 'commander.pddl'
    problem.write_text(problem.read_text().replace('(at commander room8)',
                                                   '(at commander room5)'))
    after = load_agent(scenario.humans[0]).task
    assert '(at commander room8)' in map(str, before.facts_of(before.init))
    assert '(at commander room5)' in map(str, after.facts_of(after.init))


def test_quirk_warnings_reach_every_reading_block(tmp_path):
    folder = _copy(tmp_path)
    domain = folder / 'domain.pddl'
    domain.write_text(domain.read_text().replace('(at ?x - locatable', '(at ?x -locatable'))
    scenario = load_scenario(folder)
    for _ in range(2):  # the second reading comes from the cache
        seen = []
        with reading(report=seen.append):
            load_agent(scenario.humans[0])
        assert [w.line for w in seen] == [9], seen
        assert 'domain.pddl' in seen[0].path
