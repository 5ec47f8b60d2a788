# The cohab node graph as one container per node, DDS secured with SROS2 (docker/README.md).
#
#   docker compose -f docker/compose.yaml up --build               the graph (belief, recognition,
#                                                                    planner, viz), kept active
#   docker compose -f docker/compose.yaml --profile replay up      + the bundled USAR bag replayed
#   docker compose -f docker/compose.yaml --profile sim up         + a closed-loop episode (world,
#                                                                    plan executive, simulated human)
#
# Every container: the same image (docker/Dockerfile), user cohab, a read-only root file system,
# no capabilities, one ROS_DOMAIN_ID on the internal network `dds` (no route out; discovery by
# multicast on that network only, UDP transport), SROS2 enforced with an enclave of its own from the
# keystore that the `keystore` service makes on first start. The lifecycle nodes are configured
# and activated, in data-flow order, by `bringup` (and `sim_bringup`), which keeps them active
# when a container restarts; each node's healthcheck passes while it is `active`. Both run
# cohab_bringup's lifecycle_manager, the one ./cohab graph and the launch file use.

name: cohab

x-image: &image
  image: cohab:jazzy
  build:
    context: ..
    dockerfile: docker/Dockerfile
  init: true
  read_only: true
  tmpfs:
    - /tmp
  cap_drop:
    - ALL
  security_opt:
    - no-new-privileges:true
  stop_signal: SIGINT
  stop_grace_period: 20s

# cohab_bringup's lifecycle manager: the `bringup` services and every node's healthcheck.
x-manager: &manager /cohab/install/cohab_bringup/lib/cohab_bringup/lifecycle_manager

# What every ROS process of the deployment shares; each service adds its enclave.
x-ros-env: &ros-env
  ROS_DOMAIN_ID: ${ROS_DOMAIN_ID:-42}
  ROS_AUTOMATIC_DISCOVERY_RANGE: SUBNET
  FASTDDS_BUILTIN_TRANSPORTS: UDPv4
  ROS_SECURITY_ENABLE: "true"
  ROS_SECURITY_STRATEGY: Enforce
  ROS_SECURITY_KEYSTORE: /cohab/keystore

x-ros: &ros
  <<: *image
  restart: on-failure
  networks:
    - dds
  volumes:
    - ../src/cohab_bringup/config/params.yaml:/cohab/config/params.yaml:ro
    - keystore:/cohab/keystore:ro
  depends_on:
    keystore:
      condition: service_completed_successfully

x-sim: &sim
  <<: *ros
  profiles:
    - sim
  volumes:
    - ../src/cohab_bringup/config/params.yaml:/cohab/config/params.yaml:ro
    - ./params.sim.yaml:/cohab/config/params.sim.yaml:ro
    - keystore:/cohab/keystore:ro

x-health: &health
  interval: 20s
  timeout: 25s
  start_period: 90s
  retries: 3

services:
  # Makes the CA (in keystore_ca, mounted here only) and one enclave per service on first start,
  # adds enclaves that are new, and publishes the enclaves to `keystore`, which the nodes mount
  # read-only. `docker compose -f docker/compose.yaml run --rm keystore --rotate` renews them all.
  keystore:
    <<: *image
    restart: "no"
    network_mode: none
    entrypoint: ["/cohab_entrypoint.sh", "/cohab/docker/keystore.sh"]
    environment:
      ROS_DOMAIN_ID: ${ROS_DOMAIN_ID:-42}
      ROS_SECURITY_KEYSTORE: /cohab/keystore
      COHAB_KEYSTORE_CA: /cohab/ca
      COHAB_ENCLAVES: >-
        /cohab/belief_node /cohab/recognition_node /cohab/planner_node /cohab/viz_node
        /cohab/bringup /cohab/replay
        /cohab/plan_executive /cohab/human_sim /cohab/world_node /cohab/sim_bringup
    volumes:
      - keystore:/cohab/keystore
      - keystore_ca:/cohab/ca

  belief_node:
    <<: *ros
    command:
      - /cohab/install/cohab_belief/lib/cohab_belief/belief_node
      - --ros-args
      - --params-file
      - /cohab/config/params.yaml
    environment:
      <<: *ros-env
      ROS_SECURITY_ENCLAVE_OVERRIDE: /cohab/belief_node
    healthcheck:
      <<: *health
      test: ["CMD", "/cohab_entrypoint.sh", *manager, "check", "/belief_node"]

  recognition_node:
    <<: *ros
    command:
      - /cohab/install/cohab_recognition/lib/cohab_recognition/recognition_node
      - --ros-args
      - --params-file
      - /cohab/config/params.yaml
    environment:
      <<: *ros-env
      ROS_SECURITY_ENCLAVE_OVERRIDE: /cohab/recognition_node
    healthcheck:
      <<: *health
      test: ["CMD", "/cohab_entrypoint.sh", *manager, "check", "/recognition_node"]

  planner_node:
    <<: *ros
    command:
      - /cohab/install/cohab_planner/lib/cohab_planner/planner_node
      - --ros-args
      - --params-file
      - /cohab/config/params.yaml
    environment:
      <<: *ros-env
      ROS_SECURITY_ENCLAVE_OVERRIDE: /cohab/planner_node
    healthcheck:
      <<: *health
      test: ["CMD", "/cohab_entrypoint.sh", *manager, "check", "/planner_node"]

  viz_node:
    <<: *ros
    command:
      - /cohab/install/cohab_viz/lib/cohab_viz/viz_node
      - --ros-args
      - --params-file
      - /cohab/config/params.yaml
    environment:
      <<: *ros-env
      ROS_SECURITY_ENCLAVE_OVERRIDE: /cohab/viz_node
    healthcheck:
      <<: *health
      test: ["CMD", "/cohab_entrypoint.sh", *manager, "check", "/viz_node"]

  # The graph's lifecycle manager: configure + activate in data-flow order (as ./cohab graph and
  # the launch file's autostart do), then keep every node active.
  bringup:
    <<: *ros
    command:
      - *manager
      - bringup
      - --name
      - cohab_bringup
      - /belief_node
      - /recognition_node
      - /planner_node
      - /viz_node
    environment:
      <<: *ros-env
      ROS_SECURITY_ENCLAVE_OVERRIDE: /cohab/bringup

  # The bundled USAR bag (12 observations of the commander, as make demo replays it), published
  # once the graph is active; one-shot: exits 0 when done.
  replay:
    <<: *ros
    profiles:
      - replay
    restart: on-failure:3
    command:
      - /cohab/install/cohab_bringup/lib/cohab_bringup/replay
      - /cohab/install/cohab_bringup/share/cohab_bringup/bags/usar_observations
      - --wait
      - "60"
      - --ack-timeout
      - "5"
    environment:
      <<: *ros-env
      ROS_SECURITY_ENCLAVE_OVERRIDE: /cohab/replay
    depends_on:
      keystore:
        condition: service_completed_successfully
      belief_node:
        condition: service_healthy
      recognition_node:
        condition: service_healthy
      planner_node:
        condition: service_healthy

  # A closed-loop episode (./cohab sim usar): the plan executive sends the robot's plan steps as
  # ExecutePlanStep goals to the simulated world, with the simulated commander; parameters in
  # docker/params.sim.yaml.
  plan_executive:
    <<: *sim
    command:
      - /cohab/install/cohab_executive/lib/cohab_executive/plan_executive
      - --ros-args
      - --params-file
      - /cohab/config/params.yaml
      - --params-file
      - /cohab/config/params.sim.yaml
    environment:
      <<: *ros-env
      ROS_SECURITY_ENCLAVE_OVERRIDE: /cohab/plan_executive
    healthcheck:
      <<: *health
      test: ["CMD", "/cohab_entrypoint.sh", *manager, "check", "/plan_executive"]

  human_sim:
    <<: *sim
    command:
      - /cohab/install/cohab_sim/lib/cohab_sim/human_sim
      - --ros-args
      - --params-file
      - /cohab/config/params.yaml
      - --params-file
      - /cohab/config/params.sim.yaml
    environment:
      <<: *ros-env
      ROS_SECURITY_ENCLAVE_OVERRIDE: /cohab/human_sim
    healthcheck:
      <<: *health
      test: ["CMD", "/cohab_entrypoint.sh", *manager, "check", "/human_sim"]

  world_node:
    <<: *sim
    command:
      - /cohab/install/cohab_sim/lib/cohab_sim/world_node
      - --ros-args
      - --params-file
      - /cohab/config/params.yaml
      - --params-file
      - /cohab/config/params.sim.yaml
    environment:
      <<: *ros-env
      ROS_SECURITY_ENCLAVE_OVERRIDE: /cohab/world_node
    healthcheck:
      <<: *health
      test: ["CMD", "/cohab_entrypoint.sh", *manager, "check", "/world_node"]

  # The episode's agents, then the world last (its activation starts the clock), once the graph
  # they plan with is active.
  sim_bringup:
    <<: *sim
    command:
      - *manager
      - bringup
      - --name
      - cohab_sim_bringup
      - /plan_executive
      - /human_sim
      - /world_node
    environment:
      <<: *ros-env
      ROS_SECURITY_ENCLAVE_OVERRIDE: /cohab/sim_bringup
    depends_on:
      keystore:
        condition: service_completed_successfully
      belief_node:
        condition: service_healthy
      recognition_node:
        condition: service_healthy
      planner_node:
        condition: service_healthy

networks:
  dds:
    internal: true

volumes:
  keystore:
  keystore_ca:
