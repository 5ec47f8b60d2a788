# A resource profile G (section 2.3): probability over plan steps that a human's predicted plans
# use a resource (usage profile G^lambda) or make a fluent of it true (fluent profile G^f).
# Plan steps: step 0 = origin = now; probability[i] belongs to step origin_step + i.

uint8 USAGE=0  # kind: probability that the resource is locked (used) at the step
uint8 FLUENT=1  # kind: probability that the ground fluent holds at the step

string resource  # resource object name, e.g. "mk1"
uint8 kind  # USAGE or FLUENT
GroundAtom fluent  # the fluent f of the resource for FLUENT kind, e.g. (at mk1 room1); empty for USAGE
float64[] probability  # value in [0, 1] at step origin_step + i, i = 0..len-1
string source_agent  # human whose predicted plans produced the profile, e.g. "commander"
float64 priority  # weight of this profile in the objective, in [0, 1] (normalized human priority)
bool zero_conflict  # true: "zero conflict required" (section 2.3), a hard constraint, not a cost
