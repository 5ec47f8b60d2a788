# A T-step robot plan from the IP planner (section 2.4) and how it was obtained.

std_msgs/Header header  # stamp = when the solve finished
PlanStep[] steps  # the plan, index 1..horizon (NOOP steps included)
float64 total_cost  # sum of the action costs of the steps
float64 objective  # IP objective value (sum of the terms)
ObjectiveTerm[] terms  # objective broken into its terms
string status  # solver status: OPTIMAL, FEASIBLE, INFEASIBLE, UNKNOWN or MODEL_INVALID
string reason  # why the plan is not OPTIMAL/FEASIBLE (e.g. infeasible goal within horizon); "" if ok
float64 solve_time  # wall time of the solve, in seconds
uint32 horizon  # T, the number of plan steps
string behaviour  # compromise, opportunism, negotiation or custom (section 3)
uint32 origin_step  # absolute plan step of the origin (step 0 = now) the plan starts from
string encoding  # name of the IP encoding used, e.g. "cpsat"
uint32 awaiting_answers  # negotiation requests asked and not answered yet (0: the plan is settled)
