# The USAR world of the paper's section 3: the commander (human) and the robot share two medkits.
name: usar
description: >
  Section 3 of Chakraborti et al. (AAMAS 2016). The commander starts in room8 (beside room5, six
  moves from room2) and is believed to want triage in room1 ending without a medkit: his optimal
  plan holds mk1 during steps 7-12. The robot starts in room1 and must do triage in hall3, ending
  without a medkit.
domain: domain.pddl
humans:
  - agent: commander
    problem: commander.pddl
    priority: 1.0
    zero_conflict: false
    hypotheses:
      filter: ["(conducted_triage commander ?l)"]
      extra: ["(not (has_medkit commander))"]
      priors: uniform
robot:
  agent: robot
  problem: robot.pddl
resources:
  objects: [mk1, mk2]
  influences: ["(at {resource} ?l)"]
  in_use: ["(has ?agent {resource})"]
parameters:
  beta: 1.0
  method: exact
  behaviour: compromise
# Positions (x, y) in metres of the map's locations for RViz2/Foxglove (cohab_viz), after the
# paper's Figure 2: the halls in a row as a corridor, the rooms above and below it by their halls.
layout:
  hall1: [0, 0]
  hall2: [2, 0]
  hall3: [4, 0]
  hall4: [6, 0]
  hall5: [8, 0]
  room1: [0, 2]
  room6: [0, -2]
  room2: [2, 2]
  room4: [6, 2]
  room3: [6, 4]
  room5: [8, 2]
  room7: [8, -2]
  room8: [10, 2]                # beside room5 (section 3)
