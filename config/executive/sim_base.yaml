# sim_base_node (launch/sim_base_team.launch). robot_id, team_size, seed,
# grid/* and sensor/* come from the launch. Speeds in simulated time.
base:
  targets: 5
  speed: 2.0                      # [m/s]
  turn_rate_deg: 90.0             # [deg/s]
  time_scale: 20.0                # simulated s per wall s (free-running, no lockstep)
  rate: 20.0                      # [Hz] wall: motion steps, tf, odometry, feedback
  sensing_duration: 1.0           # [s] simulated, from request to measurement
  plan_delay: 0.2                 # [s] simulated, before a goal into a blocked cell is aborted
  abort_probability: 0.0          # any goal aborted part of the way with this probability
  blocked_cells: []               # goals into these cells are ABORTED (no path)
  rejected_cells: []              # goals into these cells are REJECTED
  sensor: simulated               # or camera: render the RGB-D view for a triggered detector_node (camera/*)
  map:                            # a nav_msgs/OccupancyGrid on subscribers/map blocks cells too
    occupied_threshold: 65        # a map cell >= this (of 100) is occupied
    unknown_is_blocked: false     # whether unknown (-1) map cells count as occupied
  action_name: move_base
  frames:
    map: map
    base_link: base_link
