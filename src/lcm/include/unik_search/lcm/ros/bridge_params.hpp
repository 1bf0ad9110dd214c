#pragma once
// Parameters of lcm_bridge_node: a plain struct with defaults, loaded from
// the node's private namespace and validated (ParamError names the bad one).
#include <cstdint>
#include <string>
#include <vector>

#include "unik_search/core/grid.hpp"
#include "unik_search/core/sensor.hpp"
#include "unik_search/lcm/auth.hpp"
#include "unik_search/lcm/team_link.hpp"
#include "unik_search/ros/params.hpp"

namespace unik::node {

constexpr const char* kDefaultLcmUrl = "udpm://239.255.76.67:7667?ttl=1";

struct BridgeParams {
  int robot_id = 0;  // -1: an observer (ground station): receives everything, sends nothing
  int team_size = 1;
  unik::GridGeometry grid;
  unik::SensorModel sensor;  // its field of view bounds the rows of a measurement
  std::string lcm_url = kDefaultLcmUrl;  // ~lcm_url
  std::string team_key_file;             // ~team_key_file (required; chmod 600)
  unik::team::TeamKey team_key;          // read from team_key_file by the loader
  std::string mission_file;              // ~mission_file (required): unik_keygen mission FILE
  unik::team::Mission mission;           // read from mission_file by the loader
  std::string robot_key_file;            // ~robot_key_file (required; chmod 600): unik_keygen robot FILE
  unik::team::RobotKey robot_key;        // read from robot_key_file by the loader
  // ~observer_key_file (an observer only; "" : none, every packet checked by
  // its signature; chmod 600): unik_keygen observer FILE, listed in the roster
  std::string observer_key_file;
  unik::team::RobotKey observer_key;     // read from observer_key_file by the loader
  int observer_id = 0;                   // its receiver id in the roster (-n), when observer_key_file is set
  std::string roster_file;               // ~roster_file (required): unik_keygen roster FILE ...
  unik::team::Roster roster;             // read from roster_file and verified by the loader
  // ~bridge/boot_counter_file: persisted start counter of the boot epoch
  // ("": $ROS_HOME/unik_search/robot_<id>_boot_counter).
  std::string boot_counter_file;
  int receive_buffer_bytes = 4 << 20;    // [bytes] kernel buffer of a udpm:// URL (bursts)
  std::string channel_prefix = "UNIK_TEAM";
  double budget_bytes_per_s = 50000.0;   // [bytes/s] requests + re-offers
  double heartbeat_period_s = 1.0;
  double request_period_s = 1.0;
  double reoffer_suppress_s = 0.5;       // [s] not re-offered when seen on the wire this recently
  double tick_period_s = 0.02;           // [s] the LCM thread's publishing period
  int inbound_capacity = 4096;           // teammates' measurements waiting for the hand-off
  int outbound_capacity = 256;           // own measurements waiting to be published
  int reoffer_capacity = 4096;           // re-offers waiting for budget
  int store_capacity = 200000;           // measurements kept to answer requests
  int max_epochs_per_robot = 64;
  double source_expiry_s = 60.0;         // [s] sources nobody advertises this long are not requested
  double handoff_period_s = 0.01;        // [s] teammates' measurements to team_measurements
  double redeliver_period_s = 1.0;       // [s] check the estimator holds what was handed over
  int pending_capacity = 200000;         // handed over, not yet seen integrated
  double peer_stale_s = 5.0;             // [s] a teammate not heard this long is STALE
  std::string durable_log;               // the estimator's durable log: restored at start ("" none)
  std::string stats_file;                // JSON counts written when the node stops ("" none)
  double warn_period_s = 5.0;            // [s] at most one warning per kind per period
  double no_publisher_warning_s = 5.0;   // [s]
  TopicParams measurements{topics::kMeasurements, 100, false};
  TopicParams integrated{topics::kIntegratedMeasurements, 1000, false};
  TopicParams team_measurements{topics::kTeamMeasurements, 1000, false};
  TopicParams team_status{topics::kTeamStatus, 1, true};  // unik_search/TeamStatus at 1 Hz
  // The heartbeat's status (v3): pose from robot_state (world_node or
  // executive_node), state from executive_node's mission_state (0 without one).
  TopicParams robot_state{topics::kRobotState, 10, false};
  TopicParams mission_state{"mission_state", 10, false};
  // Its P(done) (v5) from the robot's own belief (estimator_node).
  TopicParams belief{topics::kBelief, 10, false};
  // Accepted operator commands (executive_node, planner_node) and the
  // operator observations confirm/reject become (estimator_node).
  TopicParams operator_commands{topics::kOperatorCommands, 100, false};
  TopicParams operator_observations{topics::kOperatorObservations, 100, false};
  double operator_max_age_s = 60.0;   // [s] older operator commands are refused (stale_command)
  double operator_max_skew_s = 5.0;   // [s] so are commands this far ahead of the robot's clock
  std::string integrated_log_service = topics::kIntegratedLog;
};
// robot_id, team_size, grid/*, sensor/*, lcm_url, team_key_file, mission_file, robot_key_file, observer_key_file,
// roster_file, bridge/*.
BridgeParams loadBridgeParams(ParamReader& reader);
const std::vector<std::string>& bridgeGroups();

// The team link of this bridge; boot_epoch [us since 1970] numbers its
// heartbeats and requests.
unik::team::TeamLinkParams teamLinkParams(const BridgeParams& params, int64_t boot_epoch);

}  // namespace unik::node
