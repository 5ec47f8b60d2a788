# A goal hypothesis of a human: a conjunction of literals (an element of the set Psi, section 2.2).

string name  # human readable, e.g. "(conducted_triage commander room1) & (not (has_medkit commander))"
GoalLiteral[] literals  # conjunction of literals that make up the goal
float64 probability  # prior P(G) in BeliefState, posterior P(G | O) in GoalDistribution; in [0, 1]
