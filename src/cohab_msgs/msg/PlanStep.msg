# One step of the robot's plan.

uint32 index  # plan step, 1-based (step 0 = origin = now is the initial state)
string action  # action schema name in the robot's domain, e.g. "move"; "noop" for the no-op
string[] arguments  # ground arguments in schema order, e.g. ["robot", "room1", "hall1"]
string name  # listing name, e.g. "MOVE_ROBOT_ROOM1_HALL1" or "NOOP"
float64 cost  # action cost C (0 for NOOP)
