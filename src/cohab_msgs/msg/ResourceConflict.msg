# An actual conflict (section 4.2, metric F): two or more agents demand one resource at one step.

uint32 step  # the step of the conflict
string resource  # the resource, e.g. "mk1"
string[] agents  # the agents that demanded it, sorted
