# A request to a human to leave a resource free (section 3.3): steps where H^lambda(t) < G^lambda(t).

std_msgs/Header header  # stamp = when the request was made
string resource  # resource the robot asks for, e.g. "mk1"
StepInterval[] intervals  # plan steps (absolute) the human is asked not to use the resource
string sentence  # e.g. "Can you please not use mk1 from step 7 to 9?"
string agent  # human the request is addressed to, e.g. "commander"
