# The answer to one MeasureRequest. On success the measurement itself went
# out on the robot's measurements topic (to its estimator) before this reply.
std_msgs/Header header
int32 robot_id
uint32 request_id
bool success
string reason                 # why not (success = false), e.g. "no frame matched the action's pose in 5 s"
uint64 sequence               # the measurement's sequence number (success only)
