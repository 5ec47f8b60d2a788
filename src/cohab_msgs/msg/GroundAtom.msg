# A ground PDDL atom, e.g. (at mk1 room1).

string predicate  # predicate name, e.g. "at"
string[] arguments  # object names in predicate order, e.g. ["mk1", "room1"]
