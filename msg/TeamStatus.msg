# lcm_bridge_node's view of the team, published at 1 Hz on team_status: the
# ground station's markers (team_view_node) and status board (unik_status) read it.
std_msgs/Header header
int32 robot_id             # the bridge's own robot; -1: an observer (ground station)
int32 team_size
float64 peer_stale_after   # [s] a teammate not heard this long is stale
PeerStatus[] peers         # every teammate, by robot id
