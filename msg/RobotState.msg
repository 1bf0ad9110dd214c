# What a robot is doing, from its base (world_node in simulation, executive_node
# on a robot or with sim_base_node).
uint8 IDLE=0     # waiting for its next sensing action
uint8 MOVING=1   # travelling to its action's cell and sensing there
uint8 DONE=2     # the team's measurement budget is spent; no more actions

std_msgs/Header header             # frame_id: the map frame
int32 robot_id
uint8 state                        # IDLE, MOVING or DONE
int32 cell                         # grid cell the robot is in (or left), -1 when off the grid
geometry_msgs/Pose pose            # current pose in the map frame [m]
uint32 actions_completed           # actions finished so far (sensed, or given up by executive_node)
# Per robot id: how many of that robot's measurements the belief must hold
# before the next decision (empty: no requirement). Lets a simulation make
# every decision from a defined set of measurements.
uint32[] required_measurements
# Cells the robot's base could not reach (executive_node): the planner
# chooses no action standing in one. Sorted; empty in world_node's simulation.
int32[] unreachable_cells
