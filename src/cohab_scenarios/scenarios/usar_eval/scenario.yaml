# The USAR world of the paper's evaluation (section 4), and the robot's side of its instances.
name: usar_eval
description: >
  Section 4 of Chakraborti et al. (AAMAS 2016): the human starts in room7, the robot in room1,
  mk1 in room2, mk2 in room3; the robot must do triage in room1, ending without a medkit (its
  optimal plan, ignoring the human, costs 9). The robot side (robot.pddl, resources) of every
  instance set `./cohab eval generate` writes; human.pddl's goal is a believed one for
  `./cohab sim usar_eval`.
domain: ../usar/domain.pddl
humans:
  - agent: human
    problem: human.pddl
    priority: 1.0
    zero_conflict: false
    hypotheses:
      filter: ["(conducted_triage human ?l)"]
      extra: ["(not (has_medkit human))"]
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
  method: fast
  horizon: 16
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
