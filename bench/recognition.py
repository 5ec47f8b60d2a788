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


def main(argv: list[str] | None = None) -> int:
    """Print the table, one case's median, or the exact/fast comparison."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--psi', type=int, help='|Ψ| of a single case (2..11)')
    parser.add_argument('--obs', type=int, help='observations of a single case (1..5)')
    parser.add_argument('--median-ms', action='store_true',
                        help='print only the median update time in ms (last line)')
    parser.add_argument('--repeats', type=int, default=9, help='instances per case')
    parser.add_argument('--method', choices=('exact', 'fast'), default='exact')
    parser.add_argument('--seed', type=int, default=2016)
    parser.add_argument('--compare', action='store_true', help='exact vs fast ranking')
    args = parser.parse_args(argv)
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
