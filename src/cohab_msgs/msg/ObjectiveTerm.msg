# One term of the IP objective of the solved plan.

string name  # term name, e.g. "cost", "conflict", "demand", "deviation"
float64 value  # value of the term in the solution, weight included
