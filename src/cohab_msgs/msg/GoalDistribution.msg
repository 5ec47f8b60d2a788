# Posterior over the goal hypotheses of one human given the observations (section 2.2.2).

std_msgs/Header header  # stamp = when the posterior was computed
string agent  # human agent, e.g. "commander"
Goal[] goals  # every hypothesis, posterior P(G | O) in probability (sums to 1)
uint32 observation_count  # number of observations the posterior is conditioned on
string method  # "exact" (plans with and without the observations) or "fast" (approximation)
float64 beta  # rationality parameter of the cost-gap likelihood (larger = more rational human)
