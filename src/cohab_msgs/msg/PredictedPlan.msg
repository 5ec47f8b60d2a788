# One predicted plan of a human from "now" for one goal hypothesis, with its likelihood l(pi)
# (section 2.3): the plans the resource profiles average over.

Goal goal  # the goal hypothesis the plan achieves; probability = its posterior P(G | O)
float64 weight  # plan likelihood l(pi) in [0, 1]; the weights of all of a human's plans sum to 1
AgentAction[] steps  # the plan's actions in order, step = origin_step + 1, + 2, ... (no NOOPs)
uint32 length  # number of actions of the whole plan; > len(steps) when the steps were capped
