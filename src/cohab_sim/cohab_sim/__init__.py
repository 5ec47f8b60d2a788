"""cohab_sim: the closed loop's simulation side (true world, simulated humans, robot executor)."""
