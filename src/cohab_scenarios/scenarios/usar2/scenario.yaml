# The USAR world of scenarios/usar with a second human (section 2.3, "notes on usefulness"):
# the commander (priority 1.0) and a medic (priority 0.5) share the two medkits with the robot.
name: usar2
description: >
  The world, commander and robot of scenarios/usar, plus a medic who starts in room7 and is
  believed to want triage in room4 ending without a medkit: his optimal plan fetches mk2 from
  room3 (steps 5-7 with mk2 in hand) while the commander holds mk1 during steps 7-12. The
  planner weighs the two humans' profiles by their normalised priorities, 2/3 and 1/3.
domain: ../usar/domain.pddl
humans:
  - agent: commander
    problem: ../usar/commander.pddl
    priority: 1.0
    zero_conflict: false
    hypotheses:
      filter: ["(conducted_triage commander ?l)"]
      extra: ["(not (has_medkit commander))"]
      priors: uniform
  - agent: medic
    problem: medic.pddl
    priority: 0.5
    zero_conflict: false
    hypotheses:
      filter: ["(conducted_triage medic ?l)"]
      extra: ["(not (has_medkit medic))"]
      priors: uniform
robot:
  agent: robot
  problem: ../usar/robot.pddl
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
