# Asks a robot's sensor (detector_node in triggered mode, sim_base_node in
# simulation) for exactly one measurement of `action`, taken once the robot
# stands there. Sent by executive_node on arrival; answered by MeasureReply.
std_msgs/Header header        # stamp: when asked (the measurement comes from data stamped after it); frame_id: map
int32 robot_id
uint32 request_id             # per executive run, from 1; the reply carries it back
SensingAction action
float64 position_tolerance    # [m] the sensing pose must be this close to the action's cell centre
float64 yaw_tolerance         # [rad] and this close to the heading's yaw
float64 timeout               # [s] after which the sensor gives up and replies success = false
