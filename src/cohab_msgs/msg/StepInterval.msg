# An inclusive interval of plan steps.

uint32 first  # first plan step of the interval
uint32 last  # last plan step of the interval, inclusive (last >= first)
