# The robot's belief about one human agent (section 2.1): state, goal hypotheses, observations.
# Steps are the shared step clock (README, "The step clock"); the belief is the state after step.

std_msgs/Header header  # stamp = time of the last update
string agent  # human agent this belief is about, e.g. "commander"
GroundAtom[] state  # believed current state of the world (closed world: atoms not listed are false)
Goal[] hypotheses  # goal hypothesis set Psi, with priors in probability
HumanAction[] observations  # observations accepted so far, in order of their (increasing) steps
uint32 step  # clock step of the last accepted observation (0: none) = origin of the predictions
uint32 heard_step  # clock step of the newest observation received, applied or not (0: none)
