# One observed action of a human agent (an observation for goal recognition, section 2.2).
# Steps are the shared step clock: step k is the action between the world states s_{k-1} and s_k.

std_msgs/Header header  # stamp = when the action was observed; frame_id unused
string agent  # acting human, a PDDL object name, e.g. "commander"
string action  # action schema name in the human's domain, e.g. "move"
string[] arguments  # ground arguments in schema order, e.g. ["commander", "hall1", "room1"]
uint32 step  # clock step the action was executed in, 1-based; 0 = unstamped (the next step)
