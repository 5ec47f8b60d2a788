# The robot's current state on the shared step clock, and how its last action went.

uint8 NONE=0  # outcome: no action executed yet (step 0)
uint8 SUCCEEDED=1  # outcome: last_action was applied
uint8 FAILED=2  # outcome: last_action failed; state is unchanged by it

std_msgs/Header header  # stamp = when the state was observed
string agent  # the robot, a PDDL object name, e.g. "robot"
uint32 step  # steps completed on the shared clock; state is the robot's s_step
GroundAtom[] state  # the robot's current state (its task's fluents; atoms not listed are false)
AgentAction last_action  # the action executed at this step (empty action at step 0)
uint8 outcome  # NONE, SUCCEEDED or FAILED
string reason  # why last_action failed; "" otherwise
