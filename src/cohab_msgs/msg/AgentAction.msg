# One agent's action at one step of the shared step clock (section 2: each agent does one action
# or NOOP per step). Step k is the execution of the action between the world states s_{k-1} and s_k.

string agent  # acting agent, a PDDL object name, e.g. "robot" or "commander"
string action  # action schema name in the agent's domain, e.g. "move"; "noop" for no action
string[] arguments  # ground arguments in schema order, e.g. ["robot", "room1", "hall1"]
uint32 step  # the step the action is executed in, 1-based (0 = before the first step)
