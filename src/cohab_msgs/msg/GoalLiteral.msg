# One literal of a conjunctive goal: an atom or its negation.

GroundAtom atom  # the ground atom
bool negated  # true: the goal requires the atom to be false
