"""cohab_sim: the closed loop's simulation side (the true world and its clock, the humans)."""
