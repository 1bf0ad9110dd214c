#pragma once
// Conversions between LCM types (lcmtypes/) and core types. Decoded
// measurements still go through core validateMeasurement before use.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "unik_search/core/measurement.hpp"
#include "unik_search/core/team_sim.hpp"

namespace unik_lcm {
class measurement_t;
class estimator_config_t;
}  // namespace unik_lcm

namespace unik {
namespace team {

class Authenticator;

// A measurement with the identity it has on the team channel:
// (measurement.agent_id, boot_epoch, measurement.sequence).
struct TeamMeasurement {
  Measurement measurement;
  // [us since 1970] start of the robot's sequence counter; 0: the sensing
  // node does not number its runs (its sequences must then never repeat).
  int64_t boot_epoch = 0;
  int64_t sender_utime = 0;  // [us since 1970] when it was taken
  // The packet it arrived in, as its robot signed it (teammates' measurements
  // from TeamLink, durable logs); empty otherwise. Kept so that logs and
  // re-offers carry the original signature.
  std::vector<uint8_t> packet{};
};

// Fails (with a message) when the measurement cannot be represented on the
// wire: more than measurement_t::MAX_ROWS rows, ids or cells out of the
// field types' ranges, lengths that differ.
bool toLcm(const TeamMeasurement& in, unik_lcm::measurement_t* out, std::string* error);
// Copies fields; fails on a negative sequence or epoch.
// Content is checked by validateMeasurement afterwards.
bool fromLcm(const unik_lcm::measurement_t& in, TeamMeasurement* out, std::string* error);

// Encodes and signs with `auth` (the robot's signature, then the tag),
// under its mission (mission id, signature and tag left zero when auth is
// null). Fails when auth holds no secret key of the measurement's robot.
bool encodeMeasurement(const TeamMeasurement& in, const std::string& channel,
                       const Authenticator* auth, std::vector<uint8_t>* bytes, std::string* error);

// What a durable log needs to rebuild a robot's estimator with core
// makeEstimator(inference, grid, params).
struct EstimatorConfig {
  int robot_id = 0;
  int team_size = 1;
  InferenceMethod inference = InferenceMethod::kUnik;
  int max_rows = 0;  // [cells] largest field of view; 0 skips the check
  GridGeometry grid;
  MethodParams params;  // only params.unik and params.nats matter to an estimator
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

}  // namespace team
}  // namespace unik
