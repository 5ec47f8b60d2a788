rosbag2_bagfile_information:
  compression_format: ''
  compression_mode: ''
  custom_data: null
  duration:
    nanoseconds: 5500000000
  files:
  - duration:
      nanoseconds: 5500000000
    message_count: 12
    path: usar_observations.mcap
    starting_time:
      nanoseconds_since_epoch: 1462752000000000000
  message_count: 12
  relative_file_paths:
  - usar_observations.mcap
  ros_distro: rosbags
  starting_time:
    nanoseconds_since_epoch: 1462752000000000000
  storage_identifier: mcap
  topics_with_message_count:
  - message_count: 12
    topic_metadata:
      name: /human/observations
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 10
        durability: volatile
        history: keep_last
        lifespan:
          nsec: 854775807
          sec: 9223372036
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 854775807
          sec: 9223372036
        reliability: reliable
      serialization_format: cdr
      type: cohab_msgs/msg/HumanAction
      type_description_hash: 
        RIHS01_c835b82d88adfc6a962675674f1f349aecf77c888d6776fca8fa1ecc8cc95ba5
  version: 9
