# world_node of sim_team.launch. agents and seed come from the launch
# arguments (as do targets and max_measurements, which override these).
world:
  targets: 5
  max_measurements: 800        # the team's budget; 0: unlimited
  speed: 2.0                   # [m/s] robot travel speed between cell centres
  sensing_duration: 1.0        # [s] time to sense once at the action's cell
  time_scale: 0.0              # simulated s per wall s; 0: as fast as the team computes
  lockstep: true               # process an event only when every belief caught up (deterministic)
  wait_for_robot_beliefs: true # lockstep waits on robot_<i>/belief ...
  extra_belief_topics: [/team/belief]   # ... and on these
  start_delay: 0.0             # [s] wall time before the first event (lets rosbag subscribe)
  tf_rate: 20.0                # [Hz] map -> robot_<i>/base_link
  marker_rate: 2.0             # [Hz] robot markers (when someone listens)
  stall_warning: 10.0          # [s] warn when lockstep has waited this long
  resend_period: 0.5           # [s] lockstep: resend a measurement a belief still misses
  warn_period: 5.0             # [s] rate limit of repeated warnings
  frames:
    map: map
    robot_prefix: robot_       # robot i: namespace robot_<i>, frames robot_<i>/...
    base_link: base_link
    camera: camera_link
    camera_optical: camera_optical_frame
  camera:
    x: 0.2                     # [m] camera ahead of base_link
    z: 1.5                     # [m] camera above base_link
  subscribers:
    action: {topic: action, queue_size: 10}
    belief: {topic: belief, queue_size: 10}
  publishers:
    measurements:         {topic: measurements, queue_size: 100, latch: false}
    robot_state:          {topic: robot_state, queue_size: 10, latch: true}
    ground_truth:         {topic: ground_truth, queue_size: 1, latch: true}
    ground_truth_markers: {topic: ground_truth_markers, queue_size: 1, latch: true}
    robot_markers:        {topic: robot_markers, queue_size: 2, latch: false}
