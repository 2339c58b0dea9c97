rosbag2_bagfile_information:
  version: 9
  storage_identifier: mcap
  duration:
    nanoseconds: 8265314148
  starting_time:
    nanoseconds_since_epoch: 1700000000000102578
  message_count: 249
  topics_with_message_count:
  - topic_metadata:
      name: /body_tracking_data
      type: visualization_msgs/msg/MarkerArray
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 10
        reliability: reliable
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_86cb8800b6fb05b5eff1abd7a56f62a5641d3ae9a1c29e78e67e704f1d067dcf
    message_count: 249
  compression_format: ''
  compression_mode: ''
  relative_file_paths:
  - two_bodies_0.mcap
  files:
  - path: two_bodies_0.mcap
    starting_time:
      nanoseconds_since_epoch: 1700000000000102578
    duration:
      nanoseconds: 8265314148
    message_count: 249
  custom_data:
    ngc_ros.source: 131_01.bvh
    ngc_ros.layout: ntu-25
    ngc_ros.label: ''
    ngc_ros.rate_hz: '30'
    ngc_ros.tracker: jitter_ms=3 drop_prob=0 gaps=[] seed=11
  ros_distro: jazzy
