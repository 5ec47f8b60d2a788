"""cohab_planner: the IP planner over resource profiles (section 2.4)."""
