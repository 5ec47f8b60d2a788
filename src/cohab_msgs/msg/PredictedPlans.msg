# The predicted plans of one human after one recognition update (section 2.3), heaviest first.

std_msgs/Header header  # stamp = when the plans were computed
string agent  # human agent, e.g. "commander"
uint32 origin_step  # clock step the plans start from ("now", = the profiles' origin_step)
PredictedPlan[] plans  # plans with weight > 0, by decreasing weight; at most max_plans_per_goal x goals
