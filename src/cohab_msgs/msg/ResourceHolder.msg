# Who holds a resource after a step.

string resource  # the resource, e.g. "mk1"
string holder  # the agent holding it; "" if nobody does
