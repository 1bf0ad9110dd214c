# executive_node on a robot (launch/include/executive.launch). robot_id,
# team_size and grid/* come from the launch. Times are wall-clock seconds.
executive:
  move_base_action: move_base     # actionlib server (relative: robot_<id>/move_base)
  frames:
    map: map
    base_link: base_link
  position_tolerance: 1.0         # [m] arrival: base_link to the cell centre
  yaw_tolerance_deg: 20.0         # [deg] arrival: |yaw - heading|
  settle_time: 0.5                # [s] after arrival, before asking for the measurement
  expected_speed: 0.5             # [m/s] typical base speed: goal timeout = margin + factor * distance / speed
  timeout_factor: 2.0
  timeout_margin: 20.0            # [s]
  progress_window: 20.0           # [s] no progress: the distance to the goal fell by less than
  progress_min: 0.5               # [m]   this within the window
  goal_attempts: 2                # goals per action before its cell is marked unreachable
  max_consecutive_failures: 8     # failed actions in a row -> mission failed (give-up rule)
  sensing_timeout: 5.0            # [s] wait for the one measurement
  decision_timeout: 60.0          # [s] idle without an action -> mission failed (0: wait forever)
  max_measurements: 0             # this robot's budget (0: unlimited)
  max_duration: 0.0               # [s] mission time budget (0: unlimited)
  return_home: false              # drive back to the start pose when the budget is spent (or at the declaration)
  stop_at_declaration: true       # hold (DECLARED) once the robot's belief declares the search complete (docs/declaration.md)
  rate: 20.0                      # [Hz] tf lookups and timeouts
  tf_timeout: 1.0                 # [s] an older transform counts as missing
  state_period: 1.0               # [s] robot_state and mission_state at least this often
  warn_period: 5.0                # [s] rate limit of repeated warnings
  subscribers:
    action: {topic: action, queue_size: 10}
    measure_reply: {topic: measure_reply, queue_size: 10}
  publishers:
    robot_state: {topic: robot_state, queue_size: 10, latch: true}
    mission_state: {topic: mission_state, queue_size: 10, latch: true}
    measure_request: {topic: measure_request, queue_size: 10}
