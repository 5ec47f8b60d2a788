"""cohab_belief: the robot's belief over each human (believed state, Ψ, belief node)."""
