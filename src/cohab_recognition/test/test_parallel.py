"""--jobs: goals searched in parallel give exactly the serial posterior, on every backend."""

from __future__ import annotations

import pytest
from cohab_recognition.benchmark import load_instance
from cohab_recognition.costs import ExactCosts
from cohab_recognition.parallel import shutdown_pools
from cohab_recognition.recognizer import Recognizer

from cohab_recognition import fd

INSTANCES = ('p05_psi6_obs5', 'p10_psi11_obs5')


def posterior(inst, planner: str, jobs: int, split: bool = False) -> list[tuple]:
    rec = Recognizer(inst.task, inst.hypotheses, planner=planner, jobs=jobs)
    try:
        if split:  # one observation at a time: prefixes reused by the workers' results
            for obs in inst.observations:
                rec.extend(obs)
                rec.posterior()
        else:
            rec.reset(inst.observations)
        return [(g.name, g.cost_plus, g.cost_minus, g.complete, round(g.posterior, 12))
                for g in rec.posterior()]
    finally:
        rec.close()


@pytest.mark.parametrize('planner', ['internal', 'auto', 'fd'])
def test_jobs_give_the_serial_answer(gr_dir, planner):
    """Two workers, all at once or one observation at a time: the serial costs and posterior."""
    if planner == 'fd' and not fd.available():
        pytest.skip('no Fast Downward binary')
    try:
        for name in INSTANCES:
            inst = load_instance(gr_dir / name)
            serial = posterior(inst, planner, 1)
            assert posterior(inst, planner, 2) == serial
            assert posterior(inst, planner, 2, split=True) == serial
    finally:
        shutdown_pools()


def test_parallel_plans_are_the_callers_operators(gr_dir):
    """Plans computed in worker processes come back as the task's own operator objects."""
    inst = load_instance(gr_dir / INSTANCES[1])
    costs = ExactCosts(inst.task, planner='internal', jobs=2)
    try:
        goals = [h.goal for h in inst.hypotheses]
        costs.costs_many(goals, ())
        ops = {id(op) for op in inst.task.operators}
        for goal in goals:
            plan = costs.optimal(goal).plans[0]
            assert plan and all(id(op) in ops for op in plan)
        assert costs.searches == len(goals)
    finally:
        costs.close()
        shutdown_pools()
