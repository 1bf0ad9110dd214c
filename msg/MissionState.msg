# executive_node's mission: state, why, and counts (published on change and at 1 Hz).
uint8 IDLE=0      # waiting for the planner's next action
uint8 DRIVING=1   # a move_base goal is out (or arrived and settling)
uint8 SENSING=2   # at the action's pose, waiting for its one measurement
uint8 PAUSED=3    # operator pause (~pause): goal cancelled, robot stopped
uint8 DONE=4      # budget spent (and back at the start pose if asked)
uint8 FAILED=5    # gave up, or ~abort: see reason
uint8 DECLARED=6  # the robot's belief declared the search complete: holds (or drives home) until ~resume

std_msgs/Header header
int32 robot_id
uint8 state
string state_name             # idle, driving, sensing, paused, done, failed, declared
string reason                 # why (failure, retry, pause...); may be empty
bool has_action
SensingAction action          # the action under way (has_action)
uint32 actions_received
uint32 goals_sent
uint32 goals_succeeded
uint32 goals_aborted
uint32 goals_rejected
uint32 goals_timed_out
uint32 arrivals               # goals SUCCEEDED within tolerance: each asked for one measurement
uint32 measurements           # measurements the sensor delivered
uint32 sensing_failures
int32[] unreachable_cells     # sorted cells this robot could not reach
SensingAction[] sensed        # every action a measurement was taken from, in order
