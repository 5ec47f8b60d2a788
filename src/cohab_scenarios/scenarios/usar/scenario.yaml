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
  horizon: 12
  behaviour: compromise
