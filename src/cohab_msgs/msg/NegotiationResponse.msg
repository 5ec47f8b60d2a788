# A human's answer to a NegotiationRequest (section 3.3).

std_msgs/Header header  # stamp = when the human answered
string agent  # the human answering, e.g. "commander"
string resource  # the resource of the request, e.g. "mk1"
StepInterval[] intervals  # the request's intervals (absolute steps), as asked
bool accepted  # true: the human leaves the resource free in those steps; false: refused
string reason  # optional free text, e.g. "I need it now"
