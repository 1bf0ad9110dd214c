# One sensing measurement (X_t, y_t) of one robot: row q says the detector
# read y[q] for grid cell cells[q], seen at range ranges[q] from the action's
# cell centre. Estimators integrate each (robot_id, boot_epoch, sequence) once.
std_msgs/Header header   # stamp: when it was sensed; frame_id: the sensing camera's frame
int32 robot_id           # 0-based id of the robot that took it
uint64 boot_epoch        # identifies one run of that robot (set by the LCM layer; 0 if unused)
uint64 sequence          # per-robot counter, from 0 at each boot epoch
SensingAction action     # where and how it was sensed
int32[] cells            # FOV cell indices, one per row
float64[] y              # detector output per row, in [0, 1]
float64[] ranges         # [cells] robot-to-cell distance per row
float64[] visibility     # per row the share of its cell the sensor saw, in [0, 1] (0: hidden behind an occluder);
                         # empty: every row fully seen. Other lengths, NaN, values outside [0, 1]: refused
uint8[] signed_packet    # a teammate's measurement as its robot signed it (LCM measurement_t bytes from the
                         # bridge; the estimator's durable log keeps them); empty otherwise
