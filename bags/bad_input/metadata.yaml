rosbag2_bagfile_information:
  version: 9
  storage_identifier: mcap
  duration:
    nanoseconds: 9166666667
  starting_time:
    nanoseconds_since_epoch: 1700000000000000000
  message_count: 231
  topics_with_message_count:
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
    message_count: 231
  compression_format: ''
  compression_mode: ''
  relative_file_paths:
  - bad_input_0.mcap
  files:
  - path: bad_input_0.mcap
    starting_time:
      nanoseconds_since_epoch: 1700000000000000000
    duration:
      nanoseconds: 9166666667
    message_count: 231
  custom_data:
    ngc_ros.source: 131_03.bvh
    ngc_ros.layout: ntu-25
    ngc_ros.label: ''
    ngc_ros.rate_hz: '30'
    ngc_ros.tracker: jitter_ms=0 drop_prob=0 gaps=[(5.0, 1.5)] seed=0
    ngc_ros.faults: 'frame 30: non-finite joint; frame 31: non-finite joint; frame
      45: 24 joints instead of 25; frame 46: no joints at all; frame 60: a coordinate
      of 1 km; frame 75: zero stamp; frame 90: stamp 0.1 s before the previous frame;
      frame 105: the previous frame''s stamp again; frame 120: another frame_id'
  ros_distro: jazzy
