"""plots: the episode and recognition PNGs (no ROS): written, PNG, exactly the width asked."""

from __future__ import annotations

import struct
from pathlib import Path

import pytest
from cohab_core.profile import ProfileKind, ProfileSet, ResourceProfile
from cohab_core.task import Fact
from cohab_core.world_step import ActionOutcome, Conflict
from cohab_viz.plots import (
    EpisodeRecord,
    Replan,
    episode_figure,
    plot_path_problem,
    recognition_figure,
    short_label,
)

PNG_SIGNATURE = b'\x89PNG\r\n\x1a\n'


def png_size(path: Path) -> tuple[int, int]:
    """Width and height from the IHDR chunk, which follows the signature."""
    head = path.read_bytes()[:24]
    assert head[:8] == PNG_SIGNATURE and head[12:16] == b'IHDR'
    return struct.unpack('>II', head[16:24])


def record(steps: int = 14, humans: int = 1) -> EpisodeRecord:
    """A synthetic episode: humans carry mk1 for a while, the robot moves, fails once."""
    names = [f'human{i}' for i in range(humans)]
    span = range(1, steps + 1)
    actions: dict[str, list[ActionOutcome | None]] = {}
    for h in names:
        actions[h] = [ActionOutcome(h, 'move', (h, f'room{t}', f'room{t + 1}')) if t % 3 else
                      ActionOutcome(h, 'pick_up_medkit', (h, 'mk1', f'room{t}')) for t in span]
    actions['robot'] = [ActionOutcome('robot', 'noop') if t < 4 else
                        ActionOutcome('robot', 'drop_off', ('robot', 'mk1', 'hall3'), False, (),
                                      'unmet (has robot mk1)') if t == 5 else
                        ActionOutcome('robot', 'move_reverse', ('robot', 'hall2', 'hall1'))
                        for t in span]
    actions['robot'][-1] = None  # not reported
    holders = {'mk1': [names[0] if 3 <= t <= 8 else 'robot' if t > 10 else '' for t in span],
               'mk2': [''] * steps}
    usage = {(h, r): [None if t == 1 else min(1.0, 0.1 * t) if r == 'mk1' else 0.0
                      for t in span] for h in names for r in ('mk1', 'mk2')}
    return EpisodeRecord(
        steps=tuple(span), actions=actions, holders=holders,
        conflicts=(Conflict(9, 'mk1', (names[0], 'robot')),),
        replans=(Replan(2, 0.01, True), Replan(3, 0.02, False), Replan(3, 0.02, False),
                 Replan(6, 0.5, True, 'INFEASIBLE')),
        usage=usage, goals_reached={'robot': steps - 1}, title='synthetic episode')


def profile_set() -> ProfileSet:
    fluent = Fact('at', ('mk1', 'room1'))
    return ProfileSet(3, (
        ResourceProfile('mk1', ProfileKind.USAGE, (0, 0.5, 1, 1, 0.5, 0), source_agent='c'),
        ResourceProfile('mk2', ProfileKind.USAGE, (0,) * 6, source_agent='c'),
        ResourceProfile('mk1', ProfileKind.FLUENT, (0, 0, 0, 0.5, 1, 1), fluent, 'c'),
        ResourceProfile('mk2', ProfileKind.FLUENT, (0,) * 6, Fact('at', ('mk2', 'room1')), 'c'),
    ))


GOALS = [('(conducted_triage c room1) & (not (has_medkit c))', 0.6),
         ('(conducted_triage c room2) & (not (has_medkit c))', 0.3),
         ('(conducted_triage c hall1)', 0.1)]


@pytest.mark.parametrize('width', [1600, 1234, 801])
def test_episode_figure_is_a_png_of_the_width_asked(tmp_path: Path, width: int) -> None:
    path = episode_figure(record(), tmp_path / 'episode.png', width_px=width)
    assert path == tmp_path / 'episode.png' and path.stat().st_size > 1000
    w, h = png_size(path)
    assert w == width and h > 0


def test_episode_figure_grows_with_the_rows(tmp_path: Path) -> None:
    one = png_size(episode_figure(record(humans=1), tmp_path / 'one.png'))
    three = png_size(episode_figure(record(humans=3), tmp_path / 'three.png'))
    assert one[0] == three[0] == 1600 and three[1] > one[1]


def test_a_long_episode_and_a_one_step_episode(tmp_path: Path) -> None:
    assert png_size(episode_figure(record(steps=200), tmp_path / 'long.png'))[0] == 1600
    single = EpisodeRecord(steps=(1,), actions={'robot': [ActionOutcome('robot', 'noop')]})
    assert png_size(episode_figure(single, tmp_path / 'single.png'))[0] == 1600


def test_recognition_figure_is_a_png_of_the_width_asked(tmp_path: Path) -> None:
    path = recognition_figure(GOALS, profile_set(), tmp_path / 'rec.png',
                              real_goal=GOALS[1][0])
    w, h = png_size(path)
    assert (w, h > 0) == (1600, True) and path.stat().st_size > 1000
    no_profiles = recognition_figure(GOALS, ProfileSet(0, ()), tmp_path / 'none.png',
                                     width_px=1000)
    assert png_size(no_profiles)[0] == 1000
    # a fluent profile that is all zero gets no row: the same height as without it
    fewer = ProfileSet(3, profile_set().profiles[:3])
    assert png_size(recognition_figure(GOALS, fewer, tmp_path / 'fewer.png'))[1] == h


def test_record_checks_its_lengths() -> None:
    with pytest.raises(ValueError, match='holders of .mk1. has 1 entries for 2 steps'):
        EpisodeRecord(steps=(1, 2), actions={'robot': [None, None]}, holders={'mk1': ['']})
    with pytest.raises(ValueError, match='not ascending'):
        EpisodeRecord(steps=(2, 1), actions={})
    with pytest.raises(ValueError, match='not in'):
        EpisodeRecord(steps=(1,), actions={}, usage={('c', 'mk1'): [1.5]})
    with pytest.raises(ValueError, match='without steps'):
        episode_figure(EpisodeRecord(steps=(), actions={}), 'unused.png')


def test_short_labels() -> None:
    res = ('mk1', 'mk2')
    assert short_label(ActionOutcome('c', 'move', ('c', 'room8', 'room5')), 'c', res) == '→room5'
    assert short_label(ActionOutcome('c', 'pick_up_medkit', ('c', 'mk1', 'room2')), 'c', res) \
        == 'pick mk1'
    assert short_label(ActionOutcome('c', 'conduct_triage', ('c', 'room1')), 'c', res) \
        == 'triage room1'
    assert short_label(ActionOutcome('r', 'drop_off', ('r', 'mk1', 'h3'), False), 'r', res) \
        == '✗ drop mk1'
    assert short_label(ActionOutcome('c', 'noop'), 'c', res) == ''


def test_plot_path_problem(tmp_path: Path) -> None:
    assert plot_path_problem(tmp_path / 'x.png') is None
    assert plot_path_problem('x.png') is None  # the current folder
    assert plot_path_problem(tmp_path / 'missing' / 'x.png') == \
        f'no such folder: {tmp_path / "missing"}'
    assert plot_path_problem(tmp_path) == f'{tmp_path} is a folder'
    (tmp_path / 'file').write_text('')
    assert plot_path_problem(tmp_path / 'file' / 'x.png').startswith('no such folder')
