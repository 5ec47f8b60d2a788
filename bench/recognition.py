"""Benchmark of one recognition update on the USAR world (the setup of section 4).

An *update* is ``RecognitionPipeline.run`` after the k-th observation, given that the
pipeline processed observations 1..k-1 before (the node's situation): posterior over Ψ,
predicted plans and profiles. Each sample is a fresh pipeline on a freshly drawn
instance (random Ψ of size |Ψ|, random real goal, θ = first k actions of an optimal plan
for it, as ``scripts/make_gr_instances.py``), so no cache survives between samples; the
task is grounded once, outside the timing. ``cold`` is a fresh pipeline given all k
observations at once.

    ./cohab python bench/recognition.py                       # the table
    ./cohab python bench/recognition.py --psi 11 --obs 5 --median-ms
    ./cohab python bench/recognition.py --compare             # exact vs fast ranking
    ./cohab python bench/recognition.py --world building [--rooms R --resources K
        --humans H --steps N --method M --jobs J]

``--world building`` generates a building (``cohab_core.building``, seed 0) and times what
the recognition node does: *configure* (load the scenario, ground every human's task,
build the pipelines) and the *first recognition* of every human (no observation yet), then
*updates*: each human in turn does the next step of his optimal plan for his believed
goal (``building.plan``) and his pipeline runs on the belief after it (his observations so
far, his believed state, the step), for ``--steps`` steps each. The method is the
scenario's (``parameters.method``) unless ``--method`` is given.
"""

from __future__ import annotations

import argparse
import random
import statistics
import sys
import time

from cohab_core.human import Hypothesis, Observation
from cohab_core.pddl import load_task
from cohab_core.scenario import ResourceSpec, resolve
from cohab_core.task import GroundTask, goal_name
from cohab_recognition.benchmark import Generated, generate, triage_goals
from cohab_recognition.pipeline import RecognitionPipeline, RecognitionSettings
from cohab_recognition.recognizer import METHODS

WORLD = resolve('usar').parent.parent / 'usar_gr'

RESOURCES = ResourceSpec(('mk1', 'mk2'), ('(at {resource} ?l)',), ('(has ?agent {resource})',))
AGENT = 'commander'


def draw(task: GroundTask, psi: int, obs: int, rng: random.Random) -> Generated:
    """One random instance (section 4: random triage goals, θ simulated on the real one)."""
    return generate(task, triage_goals(AGENT), psi, obs, rng)


def sample(task: GroundTask, made: Generated, method: str) -> tuple[float, float]:
    """(incremental update seconds, cold seconds) of the last observation of an instance."""
    hyps = [Hypothesis(g, 1.0 / len(made.goals)) for g in made.goals]
    obs = [Observation.parse(AGENT, o, i + 1) for i, o in enumerate(made.observations)]
    settings = RecognitionSettings(method=method)
    pipe = RecognitionPipeline(task, RESOURCES, AGENT, settings)
    for k in range(len(obs)):
        pipe.run(hyps, obs[:k])
    start = time.perf_counter()
    pipe.run(hyps, obs)
    update = time.perf_counter() - start
    cold = RecognitionPipeline(task, RESOURCES, AGENT, settings)
    start = time.perf_counter()
    cold.run(hyps, obs)
    return update, time.perf_counter() - start


def case(task: GroundTask, psi: int, obs: int, repeats: int, method: str,
         seed: int) -> tuple[float, float]:
    """Median (update ms, cold ms) over ``repeats`` instances."""
    rng = random.Random(seed * 1000 + psi * 10 + obs)
    times = [sample(task, draw(task, psi, obs, rng), method) for _ in range(repeats)]
    return (1000 * statistics.median(t[0] for t in times),
            1000 * statistics.median(t[1] for t in times))


def compare(task: GroundTask, repeats: int, seed: int) -> None:
    """Exact vs fast: top-1 agreement and the real goal's rank over drawn instances."""
    rng = random.Random(seed)
    rows = []
    for psi in range(2, 12):
        for obs in range(1, 6):
            for _ in range(repeats):
                made = draw(task, psi, obs, rng)
                hyps = [Hypothesis(g, 1.0 / psi) for g in made.goals]
                theta = [Observation.parse(AGENT, o, i + 1)
                         for i, o in enumerate(made.observations)]
                outs = {m: RecognitionPipeline(task, RESOURCES, AGENT, RecognitionSettings(m))
                        .run(hyps, theta) for m in ('exact', 'fast')}
                tops = {m: {g.goal for g in o.posterior
                            if g.posterior >= max(x.posterior for x in o.posterior) - 1e-12}
                        for m, o in outs.items()}
                real = goal_name(made.real)
                rows.append((obs, outs['exact'].rank_of(real), outs['fast'].rank_of(real),
                             bool(tops['exact'] & tops['fast']),
                             1000 * outs['exact'].seconds, 1000 * outs['fast'].seconds))
    n = len(rows)
    print(f'{n} instances (|Ψ| = 2..11, 1..5 observations, {repeats} each)')
    print('obs  real goal top-1 exact  fast   mean rank exact  fast   ranks equal')
    for obs in range(1, 6):
        sub = [r for r in rows if r[0] == obs]
        print(f'{obs:>3}  {sum(r[1] == 1 for r in sub) / len(sub):>16.2f} '
              f'{sum(r[2] == 1 for r in sub) / len(sub):>5.2f} '
              f'{statistics.mean(r[1] for r in sub):>16.2f} '
              f'{statistics.mean(r[2] for r in sub):>5.2f}'
              f' {sum(r[1] == r[2] for r in sub) / len(sub):>12.2f}')
    print(f'all  top-1 sets intersect: {sum(r[3] for r in rows) / n:.2f}; '
          f'real goal rank equal: {sum(r[1] == r[2] for r in rows) / n:.2f}; '
          f'fast better: {sum(r[2] < r[1] for r in rows) / n:.2f}, '
          f'worse: {sum(r[2] > r[1] for r in rows) / n:.2f}')
    print(f'median cold run ms: exact {statistics.median(r[4] for r in rows):.1f}, '
          f'fast {statistics.median(r[5] for r in rows):.1f}')


def building_bench(rooms: int, resources: int, humans: int, steps: int, method: str | None,
                   jobs: int) -> None:
    """``--world building`` (module docstring): configure, first recognition, updates."""
    import tempfile
    from pathlib import Path

    from cohab_belief.belief import load_beliefs
    from cohab_core.building import BuildingSpec, generate, plan, write
    from cohab_core.scenario import load_scenario
    from cohab_recognition.pipeline import scenario_pipelines

    building = generate(BuildingSpec(rooms=rooms, resources=resources, humans=humans))
    with tempfile.TemporaryDirectory(prefix='cohab_building_') as folder:
        path = write(building, Path(folder) / 'building')
        start = time.perf_counter()
        scenario = load_scenario(path)
        beliefs = load_beliefs(scenario)
        overrides = {'jobs': jobs} | ({'method': method} if method else {})
        settings = RecognitionSettings.of_scenario(scenario, **overrides)
        pipelines = scenario_pipelines(scenario, settings, beliefs)
        configure = time.perf_counter() - start
    firsts, updates = [], []
    for human in building.humans:
        belief, pipe = beliefs[human.name], pipelines[human.name]
        task = belief.task
        t = time.perf_counter()
        pipe.run(belief.hypotheses, [], task.facts_of(task.init), 0)
        firsts.append(time.perf_counter() - t)
        state, seen = task.init, []
        for k, step in enumerate(plan(building, human.name, human.start, human.goals)[:steps],
                                 start=1):
            obs = Observation.parse(human.name, step.action, k)
            state = task.operator(obs.action, obs.args, state).apply(state)
            seen.append(obs)
            t = time.perf_counter()
            pipe.run(belief.hypotheses, seen, task.facts_of(state), k)
            updates.append(time.perf_counter() - t)
    for pipe in pipelines.values():
        pipe.close()
    print(f'building: {len(building.locations)} locations, {resources} resources, '
          f'{humans} humans; method {settings.method}, planner {settings.planner}, jobs {jobs}')
    print(f'configure (load, ground, pipelines): {configure:.2f} s')
    print(f'first recognition per human: {", ".join(f"{x:.2f}" for x in firsts)} s '
          f'(configure + first: {configure + sum(firsts):.2f} s)')
    updates.sort()
    print(f'{len(updates)} updates: median {statistics.median(updates):.3f} s, p90 '
          f'{updates[int(0.9 * (len(updates) - 1))]:.3f} s, max {updates[-1]:.3f} s')


def main(argv: list[str] | None = None) -> int:
    """Print the table, one case's median, the exact/fast comparison, or a building's."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--psi', type=int, help='|Ψ| of a single case (2..11)')
    parser.add_argument('--obs', type=int, help='observations of a single case (1..5)')
    parser.add_argument('--median-ms', action='store_true',
                        help='print only the median update time in ms (last line)')
    parser.add_argument('--repeats', type=int, default=9, help='instances per case')
    parser.add_argument('--method', choices=METHODS, default='exact')
    parser.add_argument('--seed', type=int, default=2016)
    parser.add_argument('--compare', action='store_true', help='exact vs fast ranking')
    parser.add_argument('--world', choices=('usar', 'building'), default='usar')
    parser.add_argument('--rooms', type=int, default=200)
    parser.add_argument('--resources', type=int, default=20)
    parser.add_argument('--humans', type=int, default=3)
    parser.add_argument('--steps', type=int, default=15, help='updates per human (building)')
    parser.add_argument('--jobs', type=int, default=1, help='goals in parallel (building)')
    args = parser.parse_args(argv)
    if args.world == 'building':
        method = args.method if '--method' in (argv or sys.argv) else None
        building_bench(args.rooms, args.resources, args.humans, args.steps, method, args.jobs)
        return 0
    task = load_task(WORLD / 'domain.pddl', WORLD / 'commander.pddl')
    if args.compare:
        compare(task, max(1, args.repeats // 3), args.seed)
        return 0
    if args.psi is not None or args.obs is not None:
        psi, obs = args.psi or 11, args.obs or 5
        update, cold = case(task, psi, obs, args.repeats, args.method, args.seed)
        if not args.median_ms:
            print(f'|Ψ|={psi} obs={obs} {args.method}: update {update:.1f} ms, cold {cold:.1f} ms')
        print(f'{update:.1f}')
        return 0
    print(f'median update ms ({args.method}, {args.repeats} instances per cell; '
          'cold run in parentheses)')
    print('|Ψ| ' + ''.join(f'{"obs=" + str(k):>16}' for k in range(1, 6)))
    for psi in range(2, 12):
        cells = [case(task, psi, k, args.repeats, args.method, args.seed) for k in range(1, 6)]
        print(f'{psi:>3} ' + ''.join(f'{u:>8.1f} ({c:>5.1f})' for u, c in cells))
    return 0


if __name__ == '__main__':
    sys.exit(main())
