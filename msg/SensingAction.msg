# A sensing action: stand at the centre of `cell` and look along `heading`.
uint8 NORTH=0
uint8 EAST=1
uint8 SOUTH=2
uint8 WEST=3

int32 cell                  # row-major grid index of the cell the robot stands in
uint8 heading               # NORTH, EAST, SOUTH or WEST
# The robot pose the action implies, in the map frame (REP-103): the cell
# centre [m] at z = 0, yaw = the heading (0 = east, counter-clockwise positive).
geometry_msgs/Pose pose
