# Parameters of the closed-loop episode's nodes in the compose deployment (profile sim), read
# after src/cohab_bringup/config/params.yaml (which gives every node `scenario`), as
# `./cohab sim usar --step-period 0.3 --steps 45` (make demo) sets them.

/**/world_node:
  ros__parameters:
    step_period: 0.3           # seconds between two world steps
    max_steps: 45              # the clock stops after this many steps; 0 = never
    seed: 0                    # seed of the world's random faults
    start_timeout: 30.0        # step 1 waits this long at most for every agent and subscriber

/**/plan_executive:
  ros__parameters:
    agent: ""                  # "" = the scenario's robot
    default_server: /robot/execute_step  # the world serves every plan step

/**/human_sim:
  ros__parameters:
    agent: ""                  # "" = the scenario's first human
    accept: "yes"              # answer to negotiation requests: "yes", "no" or a probability
    seed: 0                    # seed of the acceptance draws
