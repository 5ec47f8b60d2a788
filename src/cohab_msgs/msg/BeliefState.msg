# The robot's belief about one human agent (section 2.1): state, goal hypotheses, observations.
# Plan steps: step 0 = origin = now, i.e. after the last accepted observation.

std_msgs/Header header  # stamp = time of the last update
string agent  # human agent this belief is about, e.g. "commander"
GroundAtom[] state  # believed current state of the world (closed world: atoms not listed are false)
Goal[] hypotheses  # goal hypothesis set Psi, with priors in probability
HumanAction[] observations  # observations accepted so far, in order (step 1..n)
string[] rejected  # human-readable reasons for observations that were not applicable
uint32 step  # number of accepted observations = absolute step index of the origin
