# All resource profiles the robot's planner must respect, on a common plan-step axis.

std_msgs/Header header  # stamp = when the profiles were computed
uint32 origin_step  # absolute plan step of index 0 of every profile (= observation count, now)
ResourceProfile[] profiles  # usage and fluent profiles of every resource and human
