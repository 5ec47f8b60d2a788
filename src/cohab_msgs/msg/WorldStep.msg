# One step of the world simulator: every agent's action and outcome, holders and conflicts.

std_msgs/Header header  # stamp = when the step was applied
uint32 step  # the step just applied (1-based); the world is now in state s_step
ActionOutcome[] outcomes  # one per agent, sorted by agent
ResourceHolder[] holders  # every declared resource after the step
ResourceConflict[] conflicts  # actual conflicts of this step (empty if none)
string[] goals_reached  # agents whose goal holds in s_step, sorted
