rosbag2_bagfile_information:
  compression_format: ''
  compression_mode: ''
  custom_data: null
  duration:
    nanoseconds: 21025000000
  files:
  - duration:
      nanoseconds: 21025000000
    message_count: 1727
    path: bumps_onto_ice.mcap
    starting_time:
      nanoseconds_since_epoch: 0
  message_count: 1727
  relative_file_paths:
  - bumps_onto_ice.mcap
  ros_distro: rosbags
  starting_time:
    nanoseconds_since_epoch: 0
  storage_identifier: mcap
  topics_with_message_count:
  - message_count: 842
    topic_metadata:
      name: /friction_wheel/samples
      offered_qos_profiles: []
      serialization_format: cdr
      type: friction_msgs/msg/WheelSamples
      type_description_hash: 
        RIHS01_6f9145716824fa3ee476feb9a0e0c30dc4bec206be02932cab42a6754f0cac40
  - message_count: 842
    topic_metadata:
      name: /ground_truth/friction
      offered_qos_profiles: []
      serialization_format: cdr
      type: friction_msgs/msg/FrictionEstimate
      type_description_hash: 
        RIHS01_6d74c2d31987f7d49bf665ca4ad10b766d00ade08e552b74159fed96c5198178
  - message_count: 43
    topic_metadata:
      name: /roadwatch/pavement_temperature
      offered_qos_profiles: []
      serialization_format: cdr
      type: sensor_msgs/msg/Temperature
      type_description_hash: 
        RIHS01_72514a14126ab9f8a9abec974c78e5610a367b59db5da355ff1fb982d5bad4b8
  version: 9
