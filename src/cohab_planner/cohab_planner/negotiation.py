"""Negotiation requests of section 3.3 and the fall-back to compromise.

The robot asks a human to leave λ alone at the steps t where H^λ(t) < G^λ(t), i.e.
n_{λ,t} = 1 in the encodings (see :mod:`cohab_planner.problem`). Steps are plan steps,
relative to the profiles' origin, as in the paper's "from step 7 to 9". A request is
addressed to each source agent whose usage profile of λ is positive at an asked step.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import replace

from cohab_core.plan import NegotiationAnswer, NegotiationRequest, intervals

from .problem import USAGE_LIMIT, PlanningProblem


def requests(problem: PlanningProblem,
             asked: Mapping[str, Sequence[int]]) -> tuple[NegotiationRequest, ...]:
    """One request per resource and source agent from the asked steps {λ: [t, ...]}."""
    out = []
    for lam in sorted(asked):
        steps = sorted(set(asked[lam]))
        if not steps:
            continue
        sources = problem.profiles.usage(lam)
        agents = sorted({p.source_agent for p in sources if any(p.at(t) > 0 for t in steps)})
        for agent in agents or ['']:
            mine = [t for t in steps
                    if not sources or any(p.source_agent == agent and p.at(t) > 0
                                          for p in sources)]
            out.append(NegotiationRequest(lam, intervals(mine), agent))
    return tuple(out)


def answer_text(request: NegotiationRequest, answer: NegotiationAnswer) -> str:
    """What a human answered, for the log: accepted, or refused (with the reason)."""
    steps = ', '.join(f'{i.first}-{i.last}' for i in request.intervals)
    if answer.accepted:
        return f'{request.agent} accepted to leave {request.resource} free at steps {steps}'
    reason = f': {answer.reason}' if answer.reason else ''
    return (f'{request.agent} refused {request.resource} at steps {steps}{reason}; falling '
            'back to compromise')


def asked_steps(problem: PlanningProblem, plan: Sequence[int | None]) -> dict[str, list[int]]:
    """Derive the steps H^λ(t) < G^λ(t) of an optimal negotiation plan from the plan.

    At an optimum n_{λ,t} = 1 exactly where the robot holds λ (g_{λ,t} = 1), G^λ(t) > 0
    and asking costs less than the conflict (k4 < k2); encodings that do not expose n use
    this.
    """
    if not problem.weights.asking_pays:
        return {}
    asked: dict[str, list[int]] = {}
    for t, held in enumerate(problem.held(plan)[1:], start=1):
        for lam in held:
            if problem.usage[lam][t] > 0:
                asked.setdefault(lam, []).append(t)
    return asked


def without_negotiation(problem: PlanningProblem) -> PlanningProblem:
    """Return the compromise problem, the fall-back when the human refuses (3.3 notes).

    The negotiation preset's fall-back is the compromise preset's: it also gets its chance
    constraint on conflicts (``problem.USAGE_LIMIT``), which negotiating has no use for.
    """
    weights = replace(problem.weights, negotiate=False, k4=0.0)
    if problem.behaviour == 'negotiation' and not weights.usage_limit:
        weights = replace(weights, usage_limit=USAGE_LIMIT)
    return replace(problem, weights=weights, behaviour='compromise')
