# Parameters of the cohab node graph (ROS 2 parameters file), used by
#   ./cohab graph SCENARIO [--params FILE]   and   ros2 launch cohab_bringup cohab.launch.py
# `scenario` is also given on the command line (-p scenario:=...), which overrides it here.
# Keys /**/NODE match the node in any namespace (e.g. one belief_node per human).

/**:
  ros__parameters:
    scenario: usar             # bundled name or path to scenario.yaml / its folder

/**/belief_node:
  ros__parameters:
    agent: ""                  # human this belief is about; "" = the scenario's first human
                               # (graph --agents / launch agents:= set it per namespace)

/**/recognition_node:
  ros__parameters:
    # each of these: the value given here or with -p, else the scenario's parameters.<name>,
    # else the default in brackets (0 / "" / -1 = not given)
    beta: 0.0                  # rationality beta > 0 (section 2.2.2) [1.0]
    method: ""                 # exact | fast | landmarks [exact]
    max_plans_per_goal: 0      # predicted plans per goal behind the profiles, 1..1000 [8]
    likelihood: ""             # spread | goal | length: weight of a goal's predicted plans [spread]

/**/planner_node:
  ros__parameters:
    horizon: 0                 # T, 1..200; 0 = the scenario's parameters.horizon, else the
                               # behaviour preset's (12, opportunism 20)
    behaviour: compromise      # compromise | opportunism | negotiation | custom (section 3)
    k1: -1.0                   # weights k1..k4 and epsilon; -1 = the behaviour preset's value
    k2: -1.0
    k3: -1.0
    k4: -1.0
    epsilon: -1.0
    negotiation_refused: false # true: negotiation falls back to compromise (section 3.3)
    time_limit: 10.0           # CP-SAT time limit per solve, s
    workers: 2                 # CP-SAT search workers, 1..64
    encoding: auto             # auto | factored | stategraph

/**/viz_node:
  ros__parameters:
    frame_id: map              # frame of the markers on cohab/markers (RViz2's fixed frame)
