# The commander's predicted plan of section 3 (6 moves room8 -> room2, pick mk1 at step 7,
# 3 moves, triage at 11, drop mk1 in room1 at 12) as profiles; other (at mk? ?l) read 0.
origin_step: 0
profiles:
- resource: mk1
  kind: usage
  source_agent: commander
  priority: 1.0
  zero_conflict: false
  values: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.0]
- resource: mk1
  kind: fluent
  fluent: (at mk1 room2)
  source_agent: commander
  priority: 1.0
  zero_conflict: false
  values: [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
- resource: mk1
  kind: fluent
  fluent: (at mk1 room1)
  source_agent: commander
  priority: 1.0
  zero_conflict: false
  values: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]
- resource: mk2
  kind: fluent
  fluent: (at mk2 room3)
  source_agent: commander
  priority: 1.0
  zero_conflict: false
  values: [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
