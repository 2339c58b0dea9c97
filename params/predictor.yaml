# Parameters of the ngc_ros predictor node:
#   ros2 run ngc_ros predictor --ros-args --params-file <share>/ngc_ros/params/predictor.yaml
# Parameters marked [dynamic] may be set while the node runs (`ros2 param set`), checked
# by the same validation (a value out of range is refused with the start-up line); every
# other one is read-only (`ros2 param describe` says "Read only" and why): restart the
# node to change it. Every number must be finite and within the range given beside it;
# a value outside stops start-up (exit 1) with one line naming the parameter, the value
# and the range. `use_sim_time`
# (rclpy built-in) may be added here too; it drives the diagnostics header stamps
# and the tick timer (tick_mode: timer); output headers always carry input stamps.
predictor:
  ros__parameters:
    # --- model ---
    model_path: ''            # checkpoint file; '' = the embedded default model. Must be a
                              # regular readable file (not a directory, device or FIFO)
    tau: 0                    # observed frames per inference; 0 = the checkpoint's value
                              # (range in [0, 10000]).
    horizon: 0                # predicted frames; 0 = the checkpoint's value (range in [0, 10000]).
                              # A non-zero tau or horizon that differs from the checkpoint
                              # stops start-up (exit 1).
    inference_threads: 1      # ONNX Runtime's intra-op threads for the network (inter-op 1,
                              # sequential); 0 = its default, one per core (range in [0, N],
                              # N = the cores this process may use). Formerly torch_threads,
                              # which still works and warns.
    precision: float32        # float32 | int8: int8 = ONNX Runtime's dynamic quantisation of
                              # the Bi-LSTM, mean joint error within 0.1 % of float32.
                              # bfloat16 is refused (exit 1): ONNX has no bfloat16 LSTM and
                              # ONNX Runtime's CPU provider no bfloat16 matrix product
    device: cpu               # cpu (ONNX Runtime) | cuda | cuda:N (N in 0..127) | auto (a GPU
                              # when torch sees one): on a GPU the same graph on ONNX Runtime's
                              # CUDA provider where onnxruntime-gpu is installed, else the torch
                              # network, in float32; a missing GPU stops start-up (exit 1).
                              # Untested on a GPU yet.

    # --- input ---
    input_topic: /human/skeleton
    input_type: pose_array    # pose_array: geometry_msgs/PoseArray, poses[i].position = joint i
                              #   (one body, id 0);
                              # body_markers: visualization_msgs/MarkerArray in the Azure Kinect
                              #   driver convention, marker id = body_id * 100 + joint index
                              #   (any number of bodies; set input_layout: k4abt-32).
    input_layout: ''          # joint layout of the tracker, in its published joint order:
                              # ntu-25 (Kinect v2), k4abt-32 (Azure Kinect), zed-34, zed-38
                              # (Stereolabs ZED), blazepose-33 (MediaPipe world landmarks),
                              # coco-17, openpose-25, h36m-17 (3D lifters), h36m-32,
                              # cmu-bvh-31, cmu-38, asf-cmu-31, kinect-v1-20 (Kinect SDK
                              # 1.x), openni-15 (OpenNI/NiTE, its millimetres / 1000);
                              # '' = the checkpoint's own layout. Each maps onto the
                              # model's joints, copying or synthesising them (README:
                              # "Input layouts"); a layout that cannot supply a model joint
                              # stops start-up naming it.
    joint_aliases: []         # extra 'input:model' joint-name pairs overriding that mapping,
                              # e.g. ['SPINE_CHEST:SpineShoulder'] or, for a tracker whose
                              # names differ, ['PELVIS:SpineBase', 'SPINE_NAVEL:SpineMid']
    up_axis: z                # up axis of the input frame, signed: x, y, z, -x, -y or -z.
                              # z: REP-103 (x forward, y left, z up); -y: a camera optical
                              # frame (x right, y down, z forward: MediaPipe world landmarks,
                              # ZED IMAGE, the Azure Kinect driver's depth_camera_link);
                              # y: Kinect v2 / v1 camera space, NTU RGB+D, OpenNI
    handedness: right         # right (ROS, cameras, Kinect) or left (Unity, Unreal, ZED's
                              # LEFT_HANDED_* systems): a left-handed input is mirrored into
                              # REP-103 for the model and the prediction mirrored back
    max_abs_coord_m: 20.0     # frames with any |coordinate| above this (metres) are rejected
                              # (range in (0, 10000] m)
    max_gap_s: 0.5            # a longer gap between input stamps resets the body's buffer, and
                              # so does a stamp more than this older than the newest; a frame
                              # less late, or with the newest stamp again, is dropped and
                              # counted (rejected_stamp_late, rejected_stamp_repeat)
                              # (range in [0.002, 3600] s: one frame at 500 Hz to an hour)
    max_bodies_per_message: 16  # [dynamic] a body_markers message is read up to its first
                              # marker of a body beyond this many; the rest is dropped
                              # unread and counted (messages_over_cap, markers_over_cap),
                              # so one huge message cannot stall the input (range in
                              # [1, 32])
    input_qos: sensor_data    # sensor_data (best effort, what trackers publish) | reliable
    qos_depth: 10             # history depth of the input and output topics (range in
                              # [1, 10000])

    # --- inference schedule ---
    tick_mode: every_frame    # every_frame: infer after each input frame (latest frame wins when
                              #   inference is slower than the input: frames in between are fed
                              #   to the buffer but get no inference of their own, counted as
                              #   skipped_frames); timer: infer at tick_rate_hz
    tick_rate_hz: 25.0        # only for tick_mode: timer (range in [0.001, 1000] Hz)

    # --- action label (/human/action) ---
    # The published label is each body's label filtered over ticks: a forward (HMM) filter
    # whose per-frame chain is the CRF's learnt transitions made stochastic, fed the newest
    # frame's class probabilities (/human/action/scores, published unfiltered), then a dwell.
    # The filter starts afresh whenever the body's buffer resets.
    label_dwell_s: 1.0        # [dynamic] another label (or 'unknown') must lead at every
                              # tick this long (seconds) before the label switches to it;
                              # 0 = at once (range in [0, 3600] s)
    label_evidence_power: 0.5 # [dynamic] each tick's probabilities enter the filter raised
                              # to this power (successive windows share most of their
                              # frames, so they are no independent evidence); lower =
                              # steadier, slower (range in (0, 1])
    label_sure_above: 1.0     # [dynamic] a label whose filtered probability stays above
                              # this for label_sure_dwell_s is published without waiting
                              # out label_dwell_s; 1 = never (range in (0, 1]); 0.95 with
                              # 0.2 s halves the delay after a walk starts or stops and
                              # about doubles the label changes on held-out people
                              # (docs/runs/label_sure_switch)
    label_sure_dwell_s: 0.2   # [dynamic] seconds above label_sure_above (range in
                              # [0, 3600] s)
    label_travel_speed: 0.0   # [dynamic] a 'walking' label is published without waiting
                              # out label_dwell_s at a tick whose body's root travels at
                              # least this fast over the floor across the window (m/s);
                              # 0 = never (range in [0, 10] m/s; docs/runs/label_travel)
    label_unknown_below: -1.0 # [dynamic] publish 'unknown' while the filtered probability
                              # of the label is below this; negative = the checkpoint's
                              # calibrated unknown_below; 0 = never 'unknown' (range
                              # finite and < 1)
    label_set: controller     # controller: a person upright in place (the classes standing,
                              # still, gesturing) is published as one label, standing,
                              # with their summed probability; classes: every class as
                              # it is (the scores topic keeps every class in both)

    # --- predicted motion (/human/predicted_motion) ---
    # Per body, horizon step and joint, the newest pose held plus the factor (0..1) of the
    # network's predicted motion that fitted that body's scored predictions best (least
    # squares, fading with a half-life), scored when their future arrives: standing still
    # for a person who barely moves, the network for one who moves (core/online_blend.py).
    online_blend: true        # false: the network's future as it is
    blend_half_life_s: 1.0    # the half-life of a scored prediction: how fast the factor
                              # follows a change of person, motion or sensor
                              # (range finite and > 0 s)

    # --- prediction bounds (/human/predicted_motion/bounds) ---
    # Per body, horizon step and joint, the radius (m) around the published prediction that
    # holds the joint (where the tracker reports it then) with probability bound_coverage:
    # the checkpoint's split-conformal radii of held-out errors to start, then per body the
    # quantile tracker on two log factors as each prediction's future arrives, at step k
    # log h[k, j] += rate / sqrt(k) * (miss_j - (1 - coverage)) per joint and
    # log g[k] += pooled / sqrt(k) * (share missed - (1 - coverage)) shared by the joints
    # (within x0.5-x2; ngc_ros/core/online_bounds.py states its guarantee). A checkpoint
    # without calibrated bounds publishes none (warned once at start-up).
    bound_coverage: 0.9       # within the checkpoint's calibrated levels (0.5-0.99 for the
                              # default model) (range in (0, 1))
    bound_adaptation_rate: 0.1  # the tracker's step on a joint's log factor per scored
                              # prediction at the first step (step k: it / sqrt(k)); 0 =
                              # not adapted (range in [0, 10])
    bound_pooled_rate: 0.3    # its step on a horizon step's shared log factor (step k: it /
                              # sqrt(k)); 0 = none; both 0 = the checkpoint's radii, fixed
                              # (range in [0, 10])

    # --- outputs ---
    # Body 0 (and all PoseArray input) publishes on these topics; body k != 0 on the same
    # topics suffixed /body_<k> (e.g. /human/action/body_3), with header.frame_id unchanged.
    topic_preset: default     # default: the four topics below | rep155: REP-155 names instead,
                              # body k's outputs under /humans/bodies/b<k>/ (predicted_motion,
                              # action, action/scores, predicted_motion/markers), each body's
                              # from its first prediction until it is lost, and the tracked
                              # ids on /humans/bodies/tracked (std_msgs/String, 'b0,b3');
                              # the four topics below must then stay at their defaults
    predicted_motion_topic: /human/predicted_motion   # trajectory_msgs/MultiDOFJointTrajectory
    bounds_topic: /human/predicted_motion/bounds      # std_msgs/Float32MultiArray, dims
                                                      # 'horizon' x 'joint' x 'stamp_ns=<the
                                                      # trajectory's stamp>' (README)
    action_topic: /human/action                       # std_msgs/String, filtered label
    action_scores_topic: /human/action/scores         # std_msgs/Float32MultiArray, dim 'class'
    markers_topic: /human/predicted_motion/markers    # visualization_msgs/MarkerArray
    publish_markers: true     # [dynamic]
    bound_markers: true       # [dynamic] each joint's bound at the farthest step as a
                              # translucent sphere in the marker array
    marker_lifetime_s: 0.5    # [dynamic] markers vanish this long after their last update;
                              # 0 = they stay (range in [0, 2147483647] s: what a
                              # Duration holds)
    output_qos: reliable      # reliable | sensor_data (best effort)
    diagnostics_topic: /diagnostics   # diagnostic_msgs/DiagnosticArray: input rate, inference
                                      # latency p50/p99, rejected and skipped frames, resets,
                                      # body-tracking issues, label changes and
                                      # 'unknown' labels, buffer fill per body,
                                      # interleaved_sources (two publishers on the
                                      # input topic?), the bounds' running coverage
                                      # per horizon step
    diagnostics_rate_hz: 1.0  # [dynamic] on the steady clock, also under use_sim_time
                              # (range in [0.001, 1000] Hz)
