# An operator command this robot's lcm_bridge_node accepted from the team's
# operator channel (signed, this mission's, fresh, each once, in increasing
# sequence per sender): executive_node obeys pause/resume/abort, planner_node
# excludes no-go cells at its next decision; confirm/reject also reach the
# estimator as an operator observation (operator_observations). docs/operator.md.
uint8 PAUSE=1
uint8 RESUME=2
uint8 ABORT=3
uint8 NOGO_ADD=4
uint8 NOGO_CLEAR=5
uint8 CONFIRM=6
uint8 REJECT=7
int32 ALL_ROBOTS=-1

std_msgs/Header header   # stamp: the operator's send time
uint8 command            # PAUSE .. REJECT
int32 sender_id          # the operator
int64 sequence           # per sender, increasing
int32 robot_id           # PAUSE, RESUME, ABORT: the robot or ALL_ROBOTS; others: ALL_ROBOTS
float64 confidence       # CONFIRM, REJECT: the stated confidence, in (0.5, 0.9999]
int32[] cells            # NOGO_ADD: >= 1; NOGO_CLEAR: those (none: all); CONFIRM, REJECT: 1
