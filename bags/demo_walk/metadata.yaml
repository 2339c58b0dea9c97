rosbag2_bagfile_information:
  version: 9
  storage_identifier: mcap
  duration:
    nanoseconds: 8264586759
  starting_time:
    nanoseconds_since_epoch: 1700000000000003690
  message_count: 446
  topics_with_message_count:
  - topic_metadata:
      name: /human/action/ground_truth
      type: std_msgs/msg/String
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
      type_description_hash: RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18
    message_count: 223
  - topic_metadata:
      name: /human/skeleton
      type: geometry_msgs/msg/PoseArray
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
      type_description_hash: RIHS01_af0cc36d190e104d546d168d6b39df04fa4b4ccecf59cb4c9ed328d3d5004aa0
    message_count: 223
  compression_format: ''
  compression_mode: ''
  relative_file_paths:
  - demo_walk_0.mcap
  files:
  - path: demo_walk_0.mcap
    starting_time:
      nanoseconds_since_epoch: 1700000000000003690
    duration:
      nanoseconds: 8264586759
    message_count: 446
  custom_data:
    ngc_ros.source: 131_01.bvh
    ngc_ros.layout: ntu-25
    ngc_ros.label: walk
    ngc_ros.rate_hz: '30'
    ngc_ros.tracker: jitter_ms=3 drop_prob=0.02 gaps=[(4.0, 0.8)] seed=7
  ros_distro: jazzy
