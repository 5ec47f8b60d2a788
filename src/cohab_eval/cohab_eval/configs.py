"""The planner configurations of the paper's section 4.2, and the columns of a result row.

Table 1 varies k1/k3 at T = 16; table 2 varies T at k1/k3 = 0.5 and adds the robot's optimal
plan ignoring the human ("Optimal"); figures 5 and 6 read the k1/k3 = 0.5, T = 16 rows. The
weights are the authors' evaluation code's: k1 = 10, k2 = 100, k3 = 20, ε = 0.001, and 0.01
per step on every resource fluent the robot's own state holds (y_{f,t}: a medkit it has put
down, ``Weights.placed_cost``); a ratio k1/k3 keeps k3 = 20 and sets k1 = ratio x k3 (k1 = 1,
10, 100; docs/evaluation.md compares this with keeping k1 = 10).
"""

from __future__ import annotations

from dataclasses import dataclass

PAPER_ROBOT_LENGTH = 9
"""Steps of the robot's optimal plan (ignoring the human) in the paper's world: T = 10, 13
and 16 give it 1, 4 and 7 steps of slack."""
K1 = 10.0
K2 = 100.0
K3 = 20.0
EPSILON = 0.001
PLACED_COST = 0.01
"""c_y of the paper protocol (their ``0.01*quicksum(var[vv,t] for vv in switchList)``)."""
PROTOCOLS = ('live', 'paper', 'closed')
"""Every protocol (``protocol`` for live and paper, ``closed`` for the closed loop)."""
OPEN_LOOP = ('live', 'paper')
"""The open-loop protocols: ``eval run --protocol both``."""
POSTERIORS = ('pipss', 'fast', 'exact')
"""Goal posteriors of the paper protocol (``eval run --posterior``): the authors' (``pipss``,
the default; :mod:`cohab_eval.pipss`), or ``cohab_recognition``'s with plan-graph estimates
(``fast``) or optimal costs (``exact``)."""


@dataclass(frozen=True, slots=True)
class Config:
    """One planner configuration: a name, T and k1/k3 (``optimal``: ignore the human)."""

    name: str
    T: int
    ratio: float = K1 / K3
    optimal: bool = False

    @property
    def k1(self) -> float:
        """k1 = (k1/k3) x k3."""
        return self.ratio * K3

    @property
    def k3(self) -> float:
        """k3, fixed."""
        return K3


CONFIGS: tuple[Config, ...] = (
    Config('r0.05_T16', 16, 0.05),
    Config('r0.5_T16', 16, 0.5),
    Config('r5_T16', 16, 5.0),
    Config('r0.5_T10', 10, 0.5),
    Config('r0.5_T13', 13, 0.5),
    Config('optimal', 16, optimal=True),
)
"""Every configuration a run solves per instance (table 1, table 2, figures 5 and 6)."""
CLOSED_CONFIGS = ('r0.5_T16', 'r0.5_T10', 'r0.5_T13')
"""The configurations the ``closed`` protocol runs: k1/k3 = 0.5 at T = 16 (FIGURES), 13 and
10. An episode solves once per step (about 20 solves), so all five CP-SAT configurations
would take about 230 s on the 360 instances with 2 jobs (estimated from a sample), these
three took 142 s; ``optimal`` (the plan ignoring the human) has no closed loop."""
TABLE1 = ('r0.05_T16', 'r0.5_T16', 'r5_T16')
"""Table 1's columns: k1/k3 = 0.05, 0.5, 5.0 at T = 16."""
TABLE2 = ('r0.5_T10', 'r0.5_T13', 'r0.5_T16', 'optimal')
"""Table 2's columns: T = 10, 13, 16 and Optimal."""
FIGURES = 'r0.5_T16'
"""The configuration of figures 5 and 6 (k1/k3 = 0.5, T = 16)."""

PAPER_TABLE1 = {'C': (9.47, 6.37, 6.31), 'U': (0.18, 0.17, 0.17), 'S': (0.85, 0.579, 0.578),
                'F': (27.5, 23.0, 21.3)}
"""Table 1 of the paper, in TABLE1's order (F in %)."""
PAPER_TABLE2 = {'C': (9.0, 5.6, 4.53, 9.0), 'U': (0.469, 0.044, 0.0, None),
                'S': (1.0, 0.487, 0.253, None), 'F': (53.3, 11.9, 6.6, 53.3)}
"""Table 2 of the paper, in TABLE2's order (None: n/a; F in %)."""

def horizon(T: int, robot_length: int) -> int:
    """The horizon of a configuration's T in a world whose robot plan has ``robot_length`` steps.

    The same slack over the robot's optimal plan as T has in the paper's world (T itself
    there, whatever its number of medkits: mk1 in room2 stays the nearest).
    """
    return T + robot_length - PAPER_ROBOT_LENGTH


HORIZONS = (10, 15, 20, 25, 30, 35, 40, 45, 50, 55, 60)
"""Figure 4a: T of the solve-time curve (|Λ| = 2; the paper stops at 20; below 10 the robot's
goal is out of reach)."""
MEDKITS = (2, 3, 4, 5, 6, 7, 8)
"""Figure 4b: numbers of medkits of the solve-time curve (T = 10)."""
MEDKIT_T = 10
"""T of figure 4b's curve."""

ROW_FIELDS = (
    'instance', 'psi', 'obs', 'protocol', 'config', 'T', 'k1', 'k2', 'k3',
    'status', 'C', 'U', 'S', 'F', 'conflicts', 'robot_failed', 'robot_goal',
    'solve_s', 'recognition_s', 'real_rank', 'real_posterior',
    'goal_step', 'best_C', 'best_goal_step', 'regret_steps', 'regret_cost',
)
"""Columns of ``results.csv``, one row per instance x configuration (docs/evaluation.md).

psi = |Ψ|, obs = number of observations; status = the solver's (OPTIMAL, ...) or
``optimal-plan`` for the Optimal column; C the plan's cost; U, S the expected usage conflict and
demand success (empty where undefined); F = 1 if execution met an actual conflict, else 0;
conflicts = their number; robot_failed = 1 if a robot action failed; robot_goal = 1 if the
robot's goal held at the end; solve_s, recognition_s in seconds; real_rank = rank of the real
goal in the posterior (ties counted optimistically), real_posterior its probability. Under
``closed`` (:mod:`cohab_eval.closed`): C is the cost of the actions the robot did, U and S
its first plan's, status the first solve's, solve_s and recognition_s the episode's totals.
"""
TIMING_FIELDS = ('curve', 'protocol', 'instance', 'T', 'medkits', 'status', 'solve_s')
"""Columns of ``timing.csv``: curve ``horizon`` (figure 4a) or ``medkits`` (figure 4b)."""
