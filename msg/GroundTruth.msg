# The simulated world: where the targets are (for evaluation and RViz only).
std_msgs/Header header        # frame_id: the map frame
GridGeometry grid
int32[] targets               # sorted cell indices holding a target
int32[] robot_start_cells     # start cell per robot id
