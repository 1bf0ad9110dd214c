# One robot's estimator_node, planner_node and (on real robots)
# lcm_bridge_node: the occupancy filter (per-cell probability of a target with
# the sensor's own likelihood, docs/occupancy.md) and its Thompson planner
# with a travel penalty. robot/unik.yaml runs the paper's UnIK / TS-UnIK.
# robot.launch loads the sensor file, then this file, into each node's
# private namespace (each reads the groups it uses); robot_id, team_size and
# seed come from the launch arguments.
# Write real numbers with a dot and a signed exponent (1.0e-6, 1.0e+8): YAML 1.1
# reads 1e-6 or 1.0e8 as text.

grid:
  width: 16          # [cells] along x (east)
  height: 16         # [cells] along y (north)
  cell_size: 15.0    # [m] side of one cell (cell (0,0) spans [0, 15) m in x and y)

inference:
  method: occupancy                  # occupancy | robust | unik | lu | nats (why occupancy: docs/results.md, the robots' default method)
  occupancy:
    prior_probability: 0.02          # each cell's prior chance of a target (k/M: 5 targets on 16x16)
  robust:                            # method robust: occupancy's parameters and these (docs/occupancy.md, the robust filter)
    false_alarm: 0.1                 # share of empty rows its likelihood reads as clutter, uniform on [threshold, 1)
    miss: 0.05                       # share of targets' rows it reads as if empty (bounds one reading's evidence)
  unik:
    prior_variance: 1.0              # sigma_0^2: P_0 = sigma_0^2 I
    regularization: 0.0              # lambda_t added to the innovation covariance (0: order-independent posterior)
    detection_threshold: 0.5         # c_thr: y >= c_thr marks a possible target
    field_radial_cells: 1.0          # [cells] location field along the line of sight, +-r_u
    field_angular_deg: 15.0          # [deg] location field across it, +-theta_u
    swap_weighting: radial_gaussian  # radial_gaussian | uniform (Table I swap probabilities)
    # keep_square_root: unset, true from 2048 cells as in unik_sim (keep P = A A^T: cheaper samples on large grids)
  lu:
    constant_variance: 0.005         # LU's detection variance on every row
  nats:
    a: 0.1                           # inverse-gamma shape
    b: 1.0                           # inverse-gamma scale
    em_iterations: 30
    initial_gamma: 1.0e+8

# The stopping rule each robot's estimator applies to its own belief
# (docs/declaration.md): it declares the search complete once P(done) >= 1 -
# declare_delta at declare_persist consecutive integrations; the executive
# then stops (mission state DECLARED) until the operator resumes.
mission:
  declare_delta: 0.05          # in (0, 0.5): the share of declarations allowed to be wrong
  declare_persist: 1           # consecutive integrations meeting it, 1..100000

estimator:
  frame_id: map                # frame of the published belief and heat map
  warn_period: 5.0             # [s] at most one warning per rejection reason per period
  no_publisher_warning: 5.0    # [s] after start, warn about inputs without a publisher
  publish_heatmap: true
  # Durable measurement log: robot.launch sets the path (arg durable_log; on
  # with bridge:=true). A respawned estimator reloads it and goes on.
  durable_log:
    path: ''                   # '' : no log
    sync: true                 # fdatasync after each measurement (false: flushed only)
    key_file: ""               # team key: sign the log (lcm-logplayer can feed it to a bridge)
    mission_file: ""           # the mission the log is signed for (robot.launch: arg mission); with key_file
    robot_key_file: ""         # this robot's own key: signs own measurements (robot.launch: arg robot_key); with key_file
    roster_file: ""            # the mission's roster: verifies teammates' signatures (arg roster); with key_file
  final_belief: ''             # cell,mean,variance CSV written when the node stops ('' : none)
  subscribers:
    measurements:      {topic: measurements, queue_size: 100}
    team_measurements: {topic: team_measurements, queue_size: 1000}
  publishers:
    belief:                  {topic: belief, queue_size: 10, latch: true}
    belief_heatmap:          {topic: belief_heatmap, queue_size: 2, latch: true}
    integrated_measurements: {topic: integrated_measurements, queue_size: 1000, latch: false}
  services:
    integrated_log: integrated_log

planner:
  algorithm: ts                # ts (TS-UnIK for unik/lu, NATS-TS for nats, its own planner for occupancy) | random
  travel_penalty: 0.01         # alpha: score = reward / mean|reward| - alpha * distance / mean distance
  max_travel_cells: 0.0        # [cells] reachable radius; 0: the whole grid
  lookahead: detection_only    # detection_only | sample_detections (TS-UnIK look-ahead Sigma_z; see docs/model.md)
  nats_signal: 1.0             # NATS-TS: value of a target in the binarized sample
  belief_wait_timeout: 10.0    # [s] decide anyway when required measurements do not arrive
  service_timeout: 5.0         # [s] wait for the estimator's integrated_log service
  frame_id: map                # frame of the published goal pose
  no_publisher_warning: 5.0    # [s]
  subscribers:
    robot_state:             {topic: robot_state, queue_size: 10}
    integrated_measurements: {topic: integrated_measurements, queue_size: 1000}
  publishers:
    # Latched: a robot base (world_node) that connects after the decision still
    # gets it (a recorder such as rosbag may have been the first subscriber).
    action: {topic: action, queue_size: 10, latch: true}
    goal:   {topic: goal, queue_size: 10, latch: true}
  services:
    integrated_log: integrated_log

# lcm_bridge_node (robot.launch bridge:=true): sharing with teammates over LCM
# UDP multicast. ~lcm_url, ~team_key_file, ~mission_file, ~robot_key_file and
# ~roster_file come from the launch arguments lcm_url, team_key, mission,
# robot_key and roster (docs/security.md).
bridge:
  receive_buffer_bytes: 4194304  # [bytes] kernel receive buffer of a udpm:// URL (bursts after a blackout)
  channel_prefix: UNIK_TEAM      # channels <prefix>_MEAS, _HEARTBEAT, _REQUEST
  budget_bytes_per_s: 50000.0    # [bytes/s] requests + re-offers; new own measurements and heartbeats always go out
  heartbeat_period: 1.0          # [s] what this robot holds, to every teammate
  request_period: 1.0            # [s] asks for what heartbeats show it lacks
  reoffer_suppress: 0.5          # [s] a measurement this robot sent this recently is not re-offered again
  tick_period: 0.02              # [s] the LCM thread publishes this often
  handoff_period: 0.01           # [s] teammates' measurements go to team_measurements this often
  redeliver_period: 1.0          # [s] hands over again what the estimator does not hold after this
  peer_stale_after: 5.0          # [s] a teammate silent this long is STALE on /diagnostics and team_status
  max_epochs_per_robot: 64       # restarts of one teammate tracked; beyond, the least recently active is evicted
  source_expiry: 60.0            # [s] a source nobody advertised this long is no longer requested
  boot_counter_file: ''          # persisted start counter of the boot epoch ('' : ROS_HOME/unik_search/robot_ID_boot_counter)
  queues:                        # capacities [measurements]
    inbound: 4096                # received, waiting for the hand-off
    outbound: 256                # own, waiting to be published (beyond: re-offered on request)
    reoffer: 4096                # requested, waiting for budget (per requester, served in turn)
    store: 200000                # kept to answer teammates' requests
    pending: 200000              # handed to the estimator, not yet seen integrated
  durable_log: ''                # the estimator's log, restored at start (robot.launch sets it)
  stats_file: ''                 # JSON counts written when the node stops ('' : none)
  warn_period: 5.0               # [s] at most one warning per kind per period
  no_publisher_warning: 5.0      # [s] after start, warn about inputs without a publisher
  subscribers:
    measurements:            {topic: measurements, queue_size: 100}
    integrated_measurements: {topic: integrated_measurements, queue_size: 1000}
  publishers:
    team_measurements: {topic: team_measurements, queue_size: 1000}
    team_status: {topic: team_status, queue_size: 1, latch: true}  # every teammate at 1 Hz (ground station)
  services:
    integrated_log: integrated_log
