"""cohab_core: the ROS-free model core (PDDL model, tasks, scenarios, profiles, errors)."""
