# What one bridge knows of one teammate (lcm_bridge_node's team_status).
int32 robot_id
bool heard                 # at least one of its heartbeats or requests arrived
float64 heard_ago          # [s] since its last heartbeat or request (when heard)
bool stale                 # not heard for peer_stale_after (or never)
uint64 received            # its measurements received first-hand or re-offered, handed on
uint64 duplicates          # further copies, dropped
uint64 gaps                # its measurements known to exist and not held
uint64 heartbeats          # its heartbeats accepted
uint64 rejected            # its authenticated packets refused (any reason)
float64 link_loss          # share of its heartbeats lost on the way here, [0, 1]; -1: unknown (< 2 heard)
# From its latest heartbeat (version 3; pose_valid false and mission_state 0 before one arrives).
bool pose_valid
float64 x                  # [m] map frame
float64 y                  # [m]
float64 yaw                # [rad] from the map's x axis, counter-clockwise
uint8 mission_state        # heartbeat codes: 0 unknown, 1 idle, 2 driving, 3 sensing, 4 paused, 5 done, 6 failed, 7 declared
string mission_state_name  # unknown, idle, driving, sensing, paused, done, failed, declared
int32 measurements_own     # measurements it says it took itself (-1: not reported)
float64 probability_done   # P(done) of its own belief (heartbeat version 5), [0, 1]; -1: unknown
