# One observed action of a human agent (an observation for goal recognition, section 2.2).
# Plan steps: step 0 is the origin (now, before any observation); step k is the k-th action.

std_msgs/Header header  # stamp = when the action was observed; frame_id unused
string agent  # acting human, a PDDL object name, e.g. "commander"
string action  # action schema name in the human's domain, e.g. "move"
string[] arguments  # ground arguments in schema order, e.g. ["commander", "hall1", "room1"]
uint32 step  # index of this action in the human's observed sequence, 1-based
