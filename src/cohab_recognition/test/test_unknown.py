"""Goals whose searches hit their limits: bounded likelihood, flagged in the ranking."""

from __future__ import annotations

import json
import math

import pytest
from cohab_core.errors import RecognitionError
from cohab_core.human import Hypothesis, Observation
from cohab_core.search import SearchLimits
from cohab_core.task import Fact, GroundTask, Literal, Operator
from cohab_recognition.benchmark import PLACEHOLDER, write_instance
from cohab_recognition.cli import main
from cohab_recognition.costs import CostPair
from cohab_recognition.pipeline import RecognitionSettings
from cohab_recognition.recognizer import Recognizer, effective_delta, likelihood


def sigmoid(x: float) -> float:
    return 1 / (1 + math.exp(-x))


def test_unknown_delta_is_zero_within_the_proven_bounds():
    """Δ unknown: 0 if the bounds allow it, else the nearest bound."""
    assert effective_delta(CostPair(10, 12, plus_known=False)) == 0.0  # Δ <= 2
    assert likelihood(CostPair(10, 12, plus_known=False), 1.0) == 0.5
    assert effective_delta(CostPair(10, 15, minus_known=False)) == 5.0  # Δ >= 5
    assert likelihood(CostPair(10, 15, minus_known=False), 1.0) == pytest.approx(sigmoid(5))
    assert effective_delta(CostPair(20, 12, plus_known=False)) == -8.0  # Δ <= −8
    assert effective_delta(CostPair(7, 7, False, False)) == 0.0
    # Known infinities still decide: θ impossible, or every plan embeds θ.
    assert likelihood(CostPair(math.inf, 9, True, False), 1.0) == 0.0
    assert likelihood(CostPair(4, math.inf, False, True), 1.0) == 1.0
    assert 0.0 < likelihood(CostPair(3, 3, False, False), 2.0) < 1.0


def counter_task(n: int) -> GroundTask:
    """b0..b{n−1}, op set_i needs the lower bits set and clears them: 2^n − 1 to set all."""
    facts = tuple(Fact(f'b{i}') for i in range(n)) + (Fact('near'),)
    ops = [Operator.make(f'set{i}', (), 1, range(i), [i], [i], range(i)) for i in range(n)]
    ops.append(Operator.make('step', (), 1, [], [n], [n], []))
    return GroundTask(facts, tuple(ops), 0, (), {})


@pytest.mark.parametrize('planner', ['internal', 'auto', 'fd'])
def test_a_goal_out_of_reach_is_unknown_not_a_hang(planner):
    """Ψ = {all 20 bits (10^6 steps), near}: the far goal is unknown, the near one known."""
    from cohab_recognition import fd

    if planner == 'fd' and not fd.available():
        pytest.skip('no Fast Downward binary')
    task = counter_task(20)
    far = tuple(Literal(f) for f in task.facts[:20])
    near = (Literal(Fact('near')),)
    rec = Recognizer(task, [Hypothesis(far, 0.5), Hypothesis(near, 0.5)], planner=planner,
                     limits=SearchLimits(max_nodes=50_000, max_seconds=0.5))
    rec.extend(Observation('h', 'set0', ()))
    post = rec.posterior()
    assert not post[0].complete and post[1].complete
    assert 0.0 < post[0].likelihood < 1.0 and post[0].cost_plus >= 1
    assert math.fsum(g.posterior for g in post) == pytest.approx(1.0)
    # near: C(near+θ) = 2 (set0 step), C(near−θ) = 1: Δ = −1.
    assert (post[1].cost_plus, post[1].cost_minus) == (2, 1)


def test_settings_bound_planner_jobs_and_time():
    """Unknown planners, jobs outside 1..64 and absurd time limits are refused."""
    assert RecognitionSettings(planner='fd', jobs=4, search_seconds=2).limits.max_seconds == 2.0
    for bad in ({'planner': 'magic'}, {'jobs': 0}, {'jobs': 65}, {'jobs': 2.5},
                {'search_seconds': 0.0}, {'search_seconds': 1e9}, {'search_seconds': 'x'}):
        with pytest.raises(RecognitionError):
            RecognitionSettings(**bad)


def test_scenario_parameters_choose_the_planner(tmp_path):
    """planner, jobs and search_seconds are scenario parameters too."""
    from cohab_core.scenario import load_scenario, resolve

    text = (resolve('usar')).read_text().replace('  method: exact\n',
                                                 '  method: exact\n  planner: internal\n'
                                                 '  jobs: 2\n  search_seconds: 5\n')
    folder = tmp_path / 'usar'
    folder.mkdir()
    for f in resolve('usar').parent.iterdir():
        if f.is_file():
            (folder / f.name).write_bytes(f.read_bytes())
    (folder / 'scenario.yaml').write_text(text)
    settings = RecognitionSettings.of_scenario(load_scenario(folder))
    assert (settings.planner, settings.jobs, settings.search_seconds) == ('internal', 2, 5.0)


COUNTER_DOMAIN = """(define (domain counter)
  (:requirements :strips :negative-preconditions)
  (:predicates (b0) (b1) (b2) (b3) (b4) (b5) (b6) (b7) (b8) (b9) (b10) (b11) (b12) (b13)
               (b14) (b15) (b16) (b17) (near))
  (:action step :parameters () :precondition (not (near)) :effect (near))
  (:action set0 :parameters () :precondition (not (b0)) :effect (b0))
""" + ''.join(
    f'  (:action set{i} :parameters () :precondition (and (not (b{i})) '
    + ' '.join(f'(b{j})' for j in range(i)) + f') :effect (and (b{i}) '
    + ' '.join(f'(not (b{j}))' for j in range(i)) + '))\n' for i in range(1, 18)) + ')\n'


def test_cli_reports_unknown_goals(tmp_path, capsys):
    """--search-seconds: the far goal is unknown in JSON and marked in the text report."""
    far = tuple(Literal(Fact(f'b{i}')) for i in range(18))
    near = (Literal(Fact('near')),)
    template = (f'(define (problem p) (:domain counter) (:init) '
                f'(:goal (and {PLACEHOLDER})))\n')
    folder = write_instance(tmp_path / 'counter', COUNTER_DOMAIN, template, [far, near],
                            ['(step)'], near)
    args = [str(folder), '--planner', 'internal', '--search-seconds', '0.3', '--max-plans', '1']
    assert main([*args, '--json']) == 0
    data = json.loads(capsys.readouterr().out)
    assert data['unknown_goals'] == 1
    by_goal = {g['goal']: g for g in data['goals']}
    assert by_goal['(near)']['unknown'] is False and by_goal['(near)']['cost_plus'] == 1
    unknown = next(g for g in data['goals'] if g['unknown'])
    assert unknown['cost_plus'] is None and unknown['lower_bounds']['cost_plus'] >= 1
    assert data['real_goal_rank'] == 1
    assert main(args) == 0
    out = capsys.readouterr().out
    assert '1 goal(s) unknown' in out and '>=' in out


@pytest.mark.parametrize('bad', [['--jobs', '0'], ['--jobs', '65'], ['--search-seconds', '0']])
def test_cli_refuses_bad_sizes(gr_dir, capsys, bad):
    """Out-of-range --jobs / --search-seconds: one line on stderr, exit code 2."""
    assert main([str(gr_dir / 'p01_psi2_obs1'), *bad]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith('recognize: ')
