"""cohab_belief: the robot's model of the humans (PDDL model layer, belief, Ψ)."""
