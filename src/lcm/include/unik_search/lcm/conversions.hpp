#pragma once
// Conversions between LCM types (lcmtypes/) and core types. Decoded
// measurements still go through core validateMeasurement before use.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "unik_search/core/measurement.hpp"
#include "unik_search/core/measurement_journal.hpp"
#include "unik_search/core/search_method.hpp"

namespace unik_lcm {
class measurement_t;
class estimator_config_t;
class heartbeat_t;
class request_t;
}  // namespace unik_lcm

namespace unik::team {

class Authenticator;

// The team channel's name for a measurement record (core/measurement_journal.hpp).
using TeamMeasurement = MeasurementRecord;

// Fails (with a message) when the measurement cannot be represented on the
// wire: more than measurement_t::MAX_ROWS rows, ids or cells out of the
// field types' ranges, lengths that differ.
bool toLcm(const TeamMeasurement& in, unik_lcm::measurement_t* out, std::string* error);
// Copies fields; fails on a negative sequence or epoch.
// Content is checked by validateMeasurement afterwards.
bool fromLcm(const unik_lcm::measurement_t& in, TeamMeasurement* out, std::string* error);

// Encodes and signs with `auth` (the robot's signature, the receiver MACs,
// then the tag), under its mission (mission id, signature and tag left zero
// and no receiver MACs when auth is null). Fails when auth holds no secret
// key of the measurement's robot.
bool encodeMeasurement(const TeamMeasurement& in, const std::string& channel,
                       const Authenticator* auth, std::vector<uint8_t>* bytes, std::string* error);

// Lists in msg->receivers the robots auth.receiversOf(msg->robot_id) names
// (MACs zero: signTeamPacket writes them) and sets num_receivers.
void setReceivers(const Authenticator& auth, unik_lcm::measurement_t* msg);
void setReceivers(const Authenticator& auth, unik_lcm::heartbeat_t* msg);
void setReceivers(const Authenticator& auth, unik_lcm::request_t* msg);

// What a robot says of itself in its heartbeats (heartbeat_t, since version 3).
struct RobotStatus {
  bool pose_valid = false;  // false: x, y, yaw unknown (sent as 0)
  double x = 0.0;           // [m] map frame
  double y = 0.0;           // [m]
  double yaw = 0.0;         // [rad] from the map's x axis, counter-clockwise
  // heartbeat_t mission_state: kMissionStateUnknown .. kMissionStateDeclared.
  int mission_state = 0;
  // P(done) of the robot's own belief in [0, 1]; -1 unknown (heartbeat
  // version 5). toLcm sends anything else (NaN: a method that cannot say) as -1.
  double probability_done = -1.0;
  int64_t measurements_own = 0;   // own sequence numbers issued (held)
  int64_t operator_sequence = 0;  // highest operator command applied (0: none)
};
// heartbeat_t mission_state values: executive_node's MissionState + 1, 0 when
// there is no executive.
constexpr int kMissionStateUnknown = 0;
constexpr int kMissionStateIdle = 1;
constexpr int kMissionStateDriving = 2;
constexpr int kMissionStateSensing = 3;
constexpr int kMissionStatePaused = 4;
constexpr int kMissionStateDone = 5;
constexpr int kMissionStateFailed = 6;
constexpr int kMissionStateDeclared = 7;  // heartbeat version 5
// "unknown", "idle", ... "failed", "declared"; "invalid" outside the range.
const char* missionStateName(int mission_state);

// Writes the status fields of a heartbeat (a pose only when valid and
// finite; counts clamped to the field types).
void toLcm(const RobotStatus& in, unik_lcm::heartbeat_t* out);
// Fails with a message on a mission state out of range, a valid pose that is
// not finite, a negative count, or a P(done) that is neither -1 nor in [0, 1].
bool fromLcm(const unik_lcm::heartbeat_t& in, RobotStatus* out, std::string* error);

// What a durable log needs to rebuild a robot's estimator with core
// makeEstimator(inference, grid, params).
struct EstimatorConfig {
  int robot_id = 0;
  int team_size = 1;
  InferenceMethod inference = InferenceMethod::kUnik;
  int max_rows = 0;  // [cells] largest field of view; 0 skips the check
  GridGeometry grid;
  MethodParams params;  // params.unik, .nats or .occupancy: the one of `inference`
  int64_t created_utime = 0;  // [us since 1970]

  std::string validate() const;
};

// Every stored field as (name, text with round-trip precision), in the order
// of estimator_config_t; used to compare and to print configurations.
std::vector<std::pair<std::string, std::string>> configFields(const EstimatorConfig& config);
// Empty when a and b rebuild the same estimator, else names the first
// differing field with both values.
std::string configDifference(const EstimatorConfig& a, const EstimatorConfig& b);

void toLcm(const EstimatorConfig& in, unik_lcm::estimator_config_t* out);
bool fromLcm(const unik_lcm::estimator_config_t& in, EstimatorConfig* out, std::string* error);

}  // namespace unik::team
