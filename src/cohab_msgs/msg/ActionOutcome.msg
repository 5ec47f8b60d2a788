# What the world did with one agent's action at one step.

AgentAction action  # the action as submitted (a NOOP for an agent that submitted none)
bool succeeded  # false: a precondition did not hold in the true state; the state did not change
string reason  # why it failed, e.g. "unmet (at mk1 room1)"; "" if it succeeded
