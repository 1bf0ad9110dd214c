# A posterior over the grid (any inference method), published after each
# integrated measurement, with the robot's stopping rule on it.
std_msgs/Header header               # stamp: publication time; frame_id: the map frame of the grid
int32 robot_id                       # whose belief; -1 for an observer that hears the whole team
string method                        # inference method: unik, lu or nats
GridGeometry grid
float64[] mean                       # posterior mean per cell, row-major (occupancy: probability p of a target)
float64[] variance                   # posterior variance per cell (the diagonal of P; occupancy: p (1 - p))
int32[] support                      # estimated support, sorted: {i : mean_i > max(mean) / 2} (occupancy: p_i >= 0.5)
uint32 measurements_integrated       # total, = sum of measurements_per_robot
uint32 robots_heard                  # robots with at least one integrated measurement
uint32[] measurements_per_robot      # integrated measurements per robot id (length: team size)
float64 probability_done             # P(done) under this belief: support is exactly the targets (NaN: the method cannot say; docs/declaration.md)
bool declared                        # the stopping rule met (mission/declare_delta, declare_persist): sticky
uint32 measurements_at_declaration   # measurements integrated when it declared; 0 before
