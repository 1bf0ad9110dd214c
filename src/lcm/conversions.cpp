#include "unik_search/lcm/conversions.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <unik_lcm/estimator_config_t.hpp>
#include <unik_lcm/heartbeat_t.hpp>
#include <unik_lcm/measurement_t.hpp>
#include <unik_lcm/request_t.hpp>

#include "unik_search/lcm/auth.hpp"

namespace unik::team {

namespace {
template <typename TeamType>
void listReceivers(const Authenticator& auth, TeamType* msg) {
  msg->receivers.clear();
  for (int receiver : auth.receiversOf(msg->robot_id)) {
    typename decltype(msg->receivers)::value_type entry{};
    entry.robot_id = static_cast<int16_t>(receiver);
    msg->receivers.push_back(entry);
  }
  msg->num_receivers = static_cast<int16_t>(msg->receivers.size());
}
}  // namespace

void setReceivers(const Authenticator& auth, unik_lcm::measurement_t* msg) { listReceivers(auth, msg); }
void setReceivers(const Authenticator& auth, unik_lcm::heartbeat_t* msg) { listReceivers(auth, msg); }
void setReceivers(const Authenticator& auth, unik_lcm::request_t* msg) { listReceivers(auth, msg); }

const char* missionStateName(int mission_state) {
  switch (mission_state) {
    case kMissionStateUnknown: return "unknown";
    case kMissionStateIdle: return "idle";
    case kMissionStateDriving: return "driving";
    case kMissionStateSensing: return "sensing";
    case kMissionStatePaused: return "paused";
    case kMissionStateDone: return "done";
    case kMissionStateFailed: return "failed";
    case kMissionStateDeclared: return "declared";
  }
  return "invalid";
}

void toLcm(const RobotStatus& in, unik_lcm::heartbeat_t* out) {
  const bool pose = in.pose_valid && std::isfinite(in.x) && std::isfinite(in.y) && std::isfinite(in.yaw);
  out->pose_valid = pose ? 1 : 0;
  out->x = pose ? in.x : 0.0;
  out->y = pose ? in.y : 0.0;
  out->yaw = pose ? in.yaw : 0.0;
  const bool known = in.mission_state >= kMissionStateUnknown && in.mission_state <= kMissionStateDeclared;
  out->mission_state = static_cast<int8_t>(known ? in.mission_state : kMissionStateUnknown);
  const bool done_known = in.probability_done >= 0.0 && in.probability_done <= 1.0;  // false for NaN
  out->probability_done = done_known ? static_cast<float>(in.probability_done) : -1.0f;
  out->measurements_own = static_cast<int32_t>(
      std::clamp<int64_t>(in.measurements_own, 0, std::numeric_limits<int32_t>::max()));
  out->operator_sequence = std::max<int64_t>(in.operator_sequence, 0);
}

bool fromLcm(const unik_lcm::heartbeat_t& in, RobotStatus* out, std::string* error) {
  if (in.pose_valid != 0 && in.pose_valid != 1) {
    *error = "pose_valid " + std::to_string(in.pose_valid) + " is neither 0 nor 1";
    return false;
  }
  if (in.pose_valid == 1 && !(std::isfinite(in.x) && std::isfinite(in.y) && std::isfinite(in.yaw))) {
    *error = "a valid pose that is not finite";
    return false;
  }
  if (in.mission_state < kMissionStateUnknown || in.mission_state > kMissionStateDeclared) {
    *error = "mission_state " + std::to_string(in.mission_state) + " is outside [0, 7]";
    return false;
  }
  if (!(in.probability_done == -1.0f || (in.probability_done >= 0.0f && in.probability_done <= 1.0f))) {
    *error = "probability_done " + std::to_string(in.probability_done) + " is neither -1 nor in [0, 1]";
    return false;
  }
  if (in.measurements_own < 0 || in.operator_sequence < 0) {
    *error = "a negative measurements_own or operator_sequence";
    return false;
  }
  out->pose_valid = in.pose_valid == 1;
  out->x = in.x;
  out->y = in.y;
  out->yaw = in.yaw;
  out->mission_state = in.mission_state;
  out->probability_done = in.probability_done;
  out->measurements_own = in.measurements_own;
  out->operator_sequence = in.operator_sequence;
  return true;
}

bool toLcm(const TeamMeasurement& in, unik_lcm::measurement_t* out, std::string* error) {
  const Measurement& m = in.measurement;
  const size_t rows = m.cells.size();
  if (rows > static_cast<size_t>(unik_lcm::measurement_t::MAX_ROWS)) {
    *error = std::to_string(rows) + " rows do not fit one packet (at most " +
             std::to_string(unik_lcm::measurement_t::MAX_ROWS) + ")";
    return false;
  }
  if (m.y.size() != rows || m.ranges.size() != rows) {
    *error = "cells/y/ranges have different lengths";
    return false;
  }
  if (!m.visibility.empty() && m.visibility.size() != rows) {
    *error = "visibility has " + std::to_string(m.visibility.size()) + " entries for " + std::to_string(rows) + " rows";
    return false;
  }
  if (m.agent_id < 0 || m.agent_id > std::numeric_limits<int16_t>::max()) {
    *error = "robot id " + std::to_string(m.agent_id) + " does not fit int16";
    return false;
  }
  if (m.sequence > static_cast<uint64_t>(std::numeric_limits<int64_t>::max())) {
    *error = "sequence does not fit int64";
    return false;
  }
  out->version = unik_lcm::measurement_t::VERSION;
  out->robot_id = static_cast<int16_t>(m.agent_id);
  out->boot_epoch = in.boot_epoch;
  out->sequence = static_cast<int64_t>(m.sequence);
  out->sender_utime = in.sender_utime;
  out->action_cell = m.action.cell;
  out->action_heading = static_cast<int8_t>(m.action.heading);
  out->num_rows = static_cast<int16_t>(rows);
  out->cells.assign(m.cells.begin(), m.cells.end());
  out->y = m.y;
  out->ranges = m.ranges;
  // Every row fully seen travels as no visibility (8 bytes a row saved).
  out->visibility = hasOcclusion(m) ? m.visibility : std::vector<double>{};
  out->num_visibility = static_cast<int16_t>(out->visibility.size());
  out->num_receivers = 0;
  out->receivers.clear();
  std::fill(std::begin(out->mission_id), std::end(out->mission_id), 0);
  std::fill(std::begin(out->signature), std::end(out->signature), 0);
  std::fill(std::begin(out->tag), std::end(out->tag), 0);
  return true;
}

bool fromLcm(const unik_lcm::measurement_t& in, TeamMeasurement* out, std::string* error) {
  if (in.sequence < 0) {
    *error = "sequence " + std::to_string(in.sequence) + " is negative";
    return false;
  }
  if (in.boot_epoch < 0) {
    *error = "boot epoch " + std::to_string(in.boot_epoch) + " is negative";
    return false;
  }
  const size_t rows = in.num_rows > 0 ? static_cast<size_t>(in.num_rows) : 0;
  if (in.cells.size() != rows || in.y.size() != rows || in.ranges.size() != rows) {
    *error = "array lengths differ from num_rows";
    return false;
  }
  if (in.visibility.size() != static_cast<size_t>(std::max<int16_t>(in.num_visibility, 0))) {
    *error = "visibility length differs from num_visibility";
    return false;
  }
  Measurement& m = out->measurement;
  m.agent_id = in.robot_id;
  m.sequence = static_cast<uint64_t>(in.sequence);
  m.action.cell = in.action_cell;
  // Out-of-range headings are kept as they are for validateMeasurement to name.
  m.action.heading = static_cast<Heading>(in.action_heading);
  m.cells.assign(in.cells.begin(), in.cells.end());
  m.y = in.y;
  m.ranges = in.ranges;
  // As sent: a count other than 0 or num_rows, a NaN or a share outside
  // [0, 1] is left for validateMeasurement to name.
  m.visibility = in.visibility;
  out->boot_epoch = in.boot_epoch;
  out->sender_utime = in.sender_utime;
  return true;
}

bool encodeMeasurement(const TeamMeasurement& in, const std::string& channel,
                       const Authenticator* auth, std::vector<uint8_t>* bytes, std::string* error) {
  unik_lcm::measurement_t msg;
  if (!toLcm(in, &msg, error)) return false;
  if (auth) {
    std::copy(auth->mission().id.begin(), auth->mission().id.end(), std::begin(msg.mission_id));
    setReceivers(*auth, &msg);
  }
  bytes->resize(static_cast<size_t>(msg.getEncodedSize()));
  if (msg.encode(bytes->data(), 0, static_cast<int>(bytes->size())) != static_cast<int>(bytes->size())) {
    *error = "LCM encode failed";
    return false;
  }
  if (auth && !auth->canSignAs(in.measurement.agent_id)) {
    *error = "cannot sign robot " + std::to_string(in.measurement.agent_id) +
             "'s measurement: no secret key of it here (only the robot that took it signs it)";
    return false;
  }
  if (auth) auth->signTeamPacket(channel, bytes->data(), bytes->size());
  return true;
}

std::string EstimatorConfig::validate() const {
  if (team_size < 1 || team_size > std::numeric_limits<int16_t>::max()) {
    return "team size " + std::to_string(team_size) + " is outside [1, 32767]";
  }
  if (robot_id < 0 || robot_id >= team_size) {
    return "robot id " + std::to_string(robot_id) + " is not in the team of " +
           std::to_string(team_size);
  }
  if (max_rows < 0) return "max_rows is negative";
  const std::string grid_error = grid.validate();
  if (!grid_error.empty()) return grid_error;
  return params.validate();
}

namespace {
std::string text(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}
std::string text(int v) { return std::to_string(v); }
std::string text(bool v) { return v ? "true" : "false"; }
}  // namespace

std::vector<std::pair<std::string, std::string>> configFields(const EstimatorConfig& c) {
  const UnikParams& u = c.params.unik;
  const NatsParams& n = c.params.nats;
  const OccupancyParams& o = c.params.occupancy;
  return {{"robot_id", text(c.robot_id)},
          {"team_size", text(c.team_size)},
          {"inference", toString(c.inference)},
          {"max_rows", text(c.max_rows)},
          {"grid_width", text(c.grid.width)},
          {"grid_height", text(c.grid.height)},
          {"cell_size_m", text(c.grid.cell_size_m)},
          {"prior_variance", text(u.prior_variance)},
          {"regularization", text(u.regularization)},
          {"detection_threshold", text(u.detection_threshold)},
          {"field_radial_cells", text(u.field_radial_cells)},
          {"field_angular_deg", text(u.field_angular_deg)},
          {"swap_weighting", toString(u.swap_weighting)},
          {"swap_radial_sigma_cells", text(u.swap_radial_sigma_cells)},
          {"model_location", text(u.model_location)},
          {"binarize_observations", text(u.binarize_observations)},
          {"range_dependent_variance", text(u.range_dependent_variance)},
          {"constant_variance", text(u.constant_variance)},
          {"detection_coefficient", text(u.detection.coefficient)},
          {"detection_exponent", text(u.detection.exponent)},
          {"keep_square_root", text(u.keep_square_root)},
          {"nats_a", text(n.a)},
          {"nats_b", text(n.b)},
          {"nats_em_iterations", text(n.em_iterations)},
          {"nats_initial_gamma", text(n.initial_gamma)},
          {"nats_detection_coefficient", text(n.detection.coefficient)},
          {"nats_detection_exponent", text(n.detection.exponent)},
          {"occupancy_prior_probability", text(o.prior_probability)},
          {"occupancy_target_detection_coefficient", text(o.target_detection.coefficient)},
          {"occupancy_target_detection_exponent", text(o.target_detection.exponent)},
          {"occupancy_empty_detection_coefficient", text(o.empty_detection.coefficient)},
          {"occupancy_empty_detection_exponent", text(o.empty_detection.exponent)},
          {"occupancy_location_sigma_cells", text(o.location.radial_sigma_cells)},
          {"occupancy_report_threshold", text(o.report_threshold)},
          {"occupancy_support_rule", toString(o.support_rule)},
          {"occupancy_false_alarm", text(o.robustness.false_alarm)},
          {"occupancy_miss", text(o.robustness.miss)},
          {"robust_false_alarm", text(c.params.robust.false_alarm)},
          {"robust_miss", text(c.params.robust.miss)}};
}

std::string configDifference(const EstimatorConfig& a, const EstimatorConfig& b) {
  const auto fa = configFields(a);
  const auto fb = configFields(b);
  for (size_t i = 0; i < fa.size(); ++i) {
    if (fa[i].second != fb[i].second) {
      return fa[i].first + " is " + fa[i].second + " in one and " + fb[i].second + " in the other";
    }
  }
  return {};
}

void toLcm(const EstimatorConfig& c, unik_lcm::estimator_config_t* out) {
  const UnikParams& u = c.params.unik;
  const NatsParams& n = c.params.nats;
  out->version = unik_lcm::estimator_config_t::VERSION;
  std::fill(std::begin(out->mission_id), std::end(out->mission_id), 0);
  std::fill(std::begin(out->signature), std::end(out->signature), 0);
  std::fill(std::begin(out->tag), std::end(out->tag), 0);
  out->robot_id = static_cast<int16_t>(c.robot_id);
  out->team_size = static_cast<int16_t>(c.team_size);
  out->created_utime = c.created_utime;
  out->inference = toString(c.inference);
  out->max_rows = c.max_rows;
  out->grid_width = c.grid.width;
  out->grid_height = c.grid.height;
  out->cell_size_m = c.grid.cell_size_m;
  out->prior_variance = u.prior_variance;
  out->regularization = u.regularization;
  out->detection_threshold = u.detection_threshold;
  out->field_radial_cells = u.field_radial_cells;
  out->field_angular_deg = u.field_angular_deg;
  out->swap_weighting = toString(u.swap_weighting);
  out->swap_radial_sigma_cells = u.swap_radial_sigma_cells;
  out->model_location = u.model_location;
  out->binarize_observations = u.binarize_observations;
  out->range_dependent_variance = u.range_dependent_variance;
  out->constant_variance = u.constant_variance;
  out->detection_coefficient = u.detection.coefficient;
  out->detection_exponent = u.detection.exponent;
  out->keep_square_root = u.keep_square_root;
  out->nats_a = n.a;
  out->nats_b = n.b;
  out->nats_em_iterations = n.em_iterations;
  out->nats_initial_gamma = n.initial_gamma;
  out->nats_detection_coefficient = n.detection.coefficient;
  out->nats_detection_exponent = n.detection.exponent;
  const OccupancyParams& o = c.params.occupancy;
  out->occupancy_prior_probability = o.prior_probability;
  out->occupancy_target_detection_coefficient = o.target_detection.coefficient;
  out->occupancy_target_detection_exponent = o.target_detection.exponent;
  out->occupancy_empty_detection_coefficient = o.empty_detection.coefficient;
  out->occupancy_empty_detection_exponent = o.empty_detection.exponent;
  out->occupancy_location_sigma_cells = o.location.radial_sigma_cells;
  out->occupancy_report_threshold = o.report_threshold;
  out->occupancy_support_rule = toString(o.support_rule);
  out->occupancy_false_alarm = o.robustness.false_alarm;
  out->occupancy_miss = o.robustness.miss;
  out->robust_false_alarm = c.params.robust.false_alarm;
  out->robust_miss = c.params.robust.miss;
}

bool fromLcm(const unik_lcm::estimator_config_t& in, EstimatorConfig* out, std::string* error) {
  if (in.version != unik_lcm::estimator_config_t::VERSION) {
    *error = "estimator config version " + std::to_string(in.version) + ", this build reads " +
             std::to_string(unik_lcm::estimator_config_t::VERSION);
    return false;
  }
  EstimatorConfig c;
  if (!parseInferenceMethod(in.inference, &c.inference)) {
    *error = "unknown inference method '" + in.inference + "'";
    return false;
  }
  UnikParams& u = c.params.unik;
  if (!parseSwapWeighting(in.swap_weighting, &u.swap_weighting)) {
    *error = "unknown swap weighting '" + in.swap_weighting + "'";
    return false;
  }
  NatsParams& n = c.params.nats;
  c.robot_id = in.robot_id;
  c.team_size = in.team_size;
  c.created_utime = in.created_utime;
  c.max_rows = in.max_rows;
  c.grid.width = in.grid_width;
  c.grid.height = in.grid_height;
  c.grid.cell_size_m = in.cell_size_m;
  u.prior_variance = in.prior_variance;
  u.regularization = in.regularization;
  u.detection_threshold = in.detection_threshold;
  u.field_radial_cells = in.field_radial_cells;
  u.field_angular_deg = in.field_angular_deg;
  u.swap_radial_sigma_cells = in.swap_radial_sigma_cells;
  u.model_location = in.model_location;
  u.binarize_observations = in.binarize_observations;
  u.range_dependent_variance = in.range_dependent_variance;
  u.constant_variance = in.constant_variance;
  u.detection.coefficient = in.detection_coefficient;
  u.detection.exponent = in.detection_exponent;
  u.keep_square_root = in.keep_square_root;
  n.a = in.nats_a;
  n.b = in.nats_b;
  n.em_iterations = in.nats_em_iterations;
  n.initial_gamma = in.nats_initial_gamma;
  n.detection.coefficient = in.nats_detection_coefficient;
  n.detection.exponent = in.nats_detection_exponent;
  OccupancyParams& o = c.params.occupancy;
  if (!parseSupportRule(in.occupancy_support_rule, &o.support_rule)) {
    *error = "unknown occupancy support rule '" + in.occupancy_support_rule + "'";
    return false;
  }
  o.prior_probability = in.occupancy_prior_probability;
  o.target_detection.coefficient = in.occupancy_target_detection_coefficient;
  o.target_detection.exponent = in.occupancy_target_detection_exponent;
  o.empty_detection.coefficient = in.occupancy_empty_detection_coefficient;
  o.empty_detection.exponent = in.occupancy_empty_detection_exponent;
  o.location.radial_sigma_cells = in.occupancy_location_sigma_cells;
  o.report_threshold = in.occupancy_report_threshold;
  o.robustness = {in.occupancy_false_alarm, in.occupancy_miss};
  c.params.robust = {in.robust_false_alarm, in.robust_miss};
  const std::string invalid = c.validate();
  if (!invalid.empty()) {
    *error = "estimator config: " + invalid;
    return false;
  }
  *out = c;
  return true;
}

}  // namespace unik::team
