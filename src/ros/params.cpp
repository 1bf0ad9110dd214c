#include "unik_search/ros/params.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>

#include <ros/param.h>

#include "unik_search/core/terrain_limits.hpp"

namespace unik::node {

namespace {

const char* typeName(const XmlRpc::XmlRpcValue& value) {
  switch (value.getType()) {
    case XmlRpc::XmlRpcValue::TypeBoolean: return "a boolean";
    case XmlRpc::XmlRpcValue::TypeInt: return "an integer";
    case XmlRpc::XmlRpcValue::TypeDouble: return "a number";
    case XmlRpc::XmlRpcValue::TypeString: return "a string";
    case XmlRpc::XmlRpcValue::TypeArray: return "a list";
    case XmlRpc::XmlRpcValue::TypeStruct: return "a group";
    default: return "an unsupported value";
  }
}

std::string formatNumber(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

}  // namespace

ParamReader::ParamReader(const ros::NodeHandle& nh) : nh_(nh) {}

std::string ParamReader::resolve(const std::string& key) const { return nh_.resolveName(key); }

void ParamReader::fail(const std::string& key, const std::string& why) const {
  throw ParamError("parameter " + resolve(key) + " " + why);
}

bool ParamReader::fetch(const std::string& key, XmlRpc::XmlRpcValue* value) {
  const std::string name = resolve(key);
  read_.insert(name);
  if (!nh_.hasParam(key)) return false;
  if (!nh_.getParam(key, *value)) fail(key, "could not be read");
  return true;
}

void ParamReader::get(const std::string& key, int* value) {
  XmlRpc::XmlRpcValue v;
  if (!fetch(key, &v)) return;
  if (v.getType() != XmlRpc::XmlRpcValue::TypeInt) fail(key, std::string("is ") + typeName(v) + ", expected an integer");
  *value = static_cast<int>(v);
}

void ParamReader::get(const std::string& key, double* value) {
  XmlRpc::XmlRpcValue v;
  if (!fetch(key, &v)) return;
  if (v.getType() == XmlRpc::XmlRpcValue::TypeInt) {
    *value = static_cast<int>(v);
  } else if (v.getType() == XmlRpc::XmlRpcValue::TypeDouble) {
    *value = static_cast<double>(v);
  } else {
    // PyYAML (YAML 1.1) reads 1e-6 and 1.0e8 as strings: say so.
    std::string hint;
    if (v.getType() == XmlRpc::XmlRpcValue::TypeString) {
      const std::string text = static_cast<std::string>(v);
      char* end = nullptr;
      std::strtod(text.c_str(), &end);
      if (!text.empty() && end == text.c_str() + text.size()) {
        hint = " (YAML 1.1 reads \"" + text +
               "\" as text: write a dot and a signed exponent, e.g. 1.0e+8 or 1.0e-6)";
      }
    }
    fail(key, std::string("is ") + typeName(v) + ", expected a number" + hint);
  }
  if (!std::isfinite(*value)) fail(key, "must be a finite number, got " + formatNumber(*value));
}

void ParamReader::get(const std::string& key, bool* value) {
  XmlRpc::XmlRpcValue v;
  if (!fetch(key, &v)) return;
  if (v.getType() != XmlRpc::XmlRpcValue::TypeBoolean) fail(key, std::string("is ") + typeName(v) + ", expected true or false");
  *value = static_cast<bool>(v);
}

void ParamReader::get(const std::string& key, std::string* value) {
  XmlRpc::XmlRpcValue v;
  if (!fetch(key, &v)) return;
  if (v.getType() != XmlRpc::XmlRpcValue::TypeString) fail(key, std::string("is ") + typeName(v) + ", expected a string");
  *value = static_cast<std::string>(v);
}

void ParamReader::get(const std::string& key, std::vector<int>* value) {
  XmlRpc::XmlRpcValue v;
  if (!fetch(key, &v)) return;
  std::vector<int> out;
  if (v.getType() == XmlRpc::XmlRpcValue::TypeString) {
    // "3,17,40" (what a command line or a roslaunch arg passes); "" is empty.
    const std::string text = static_cast<std::string>(v);
    size_t start = 0;
    while (start < text.size()) {
      const size_t comma = std::min(text.find(',', start), text.size());
      const std::string item = text.substr(start, comma - start);
      size_t used = 0;
      int number = 0;
      try {
        number = std::stoi(item, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (item.empty() || used != item.size()) fail(key, "'" + item + "' in '" + text + "' is not an integer");
      out.push_back(number);
      start = comma + 1;
    }
  } else if (v.getType() == XmlRpc::XmlRpcValue::TypeInt) {
    out.push_back(static_cast<int>(v));  // one value ("_cells:=5" on a command line)
  } else if (v.getType() == XmlRpc::XmlRpcValue::TypeArray) {
    for (int i = 0; i < v.size(); ++i) {
      if (v[i].getType() != XmlRpc::XmlRpcValue::TypeInt) {
        fail(key, "entry " + std::to_string(i) + " is " + typeName(v[i]) + ", expected an integer");
      }
      out.push_back(static_cast<int>(v[i]));
    }
  } else {
    fail(key, std::string("is ") + typeName(v) + ", expected a list of integers or \"3,17,40\"");
  }
  *value = std::move(out);
}

void ParamReader::get(const std::string& key, std::vector<std::string>* value) {
  XmlRpc::XmlRpcValue v;
  if (!fetch(key, &v)) return;
  if (v.getType() != XmlRpc::XmlRpcValue::TypeArray) fail(key, std::string("is ") + typeName(v) + ", expected a list of strings");
  std::vector<std::string> out;
  for (int i = 0; i < v.size(); ++i) {
    if (v[i].getType() != XmlRpc::XmlRpcValue::TypeString) {
      fail(key, "entry " + std::to_string(i) + " is " + typeName(v[i]) + ", expected a string");
    }
    out.push_back(static_cast<std::string>(v[i]));
  }
  *value = std::move(out);
}

void ParamReader::require(const std::string& key, int* value) {
  if (!nh_.hasParam(key)) fail(key, "is required but not set");
  get(key, value);
}

void ParamReader::checkRange(const std::string& key, int value, int lo, int hi) const {
  if (value < lo || value > hi) {
    fail(key, "= " + std::to_string(value) + " is outside [" + std::to_string(lo) + ", " +
                  std::to_string(hi) + "]");
  }
}

void ParamReader::checkAtLeast(const std::string& key, double value, double lo) const {
  if (!(value >= lo)) fail(key, "= " + formatNumber(value) + " must be >= " + formatNumber(lo));
}

void ParamReader::checkPositive(const std::string& key, double value) const {
  if (!(value > 0.0)) fail(key, "= " + formatNumber(value) + " must be > 0");
}

void ParamReader::checkRange(const std::string& key, double value, double lo, double hi) const {
  if (!(value >= lo && value <= hi)) {
    fail(key, "= " + formatNumber(value) + " is outside [" + formatNumber(lo) + ", " +
                  formatNumber(hi) + "]");
  }
}

void ParamReader::checkOneOf(const std::string& key, const std::string& value,
                             const std::vector<std::string>& allowed) const {
  for (const std::string& a : allowed) {
    if (value == a) return;
  }
  std::string list;
  for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
  fail(key, "= \"" + value + "\" is not one of: " + list);
}

void ParamReader::getAtLeast(const std::string& key, double* value, double lo) {
  get(key, value);
  checkAtLeast(key, *value, lo);
}

void ParamReader::getInRange(const std::string& key, int* value, int lo, int hi) {
  get(key, value);
  checkRange(key, *value, lo, hi);
}

void ParamReader::getInRange(const std::string& key, double* value, double lo, double hi) {
  get(key, value);
  checkRange(key, *value, lo, hi);
}

void ParamReader::getNonEmpty(const std::string& key, std::string* value) {
  get(key, value);
  if (value->empty()) fail(key, "must not be empty");
}

std::vector<std::string> ParamReader::unreadParameters(const std::vector<std::string>& groups) const {
  std::vector<std::string> names;
  if (!nh_.getParamNames(names)) return {};
  std::vector<std::string> unread;
  for (const std::string& name : names) {
    for (const std::string& group : groups) {
      const std::string prefix = resolve(group) + "/";
      if (name.compare(0, prefix.size(), prefix) == 0 && !read_.count(name)) {
        unread.push_back(name);
        break;
      }
    }
  }
  std::sort(unread.begin(), unread.end());
  return unread;
}

TopicParams readTopic(ParamReader& reader, const std::string& group, TopicParams defaults) {
  TopicParams out = defaults;
  reader.get(group + "/topic", &out.topic);
  reader.get(group + "/queue_size", &out.queue_size);
  reader.get(group + "/latch", &out.latch);
  if (out.topic.empty()) reader.fail(group + "/topic", "must not be empty");
  reader.checkRange(group + "/queue_size", out.queue_size, 1, 1000000);
  return out;
}

unik::GridGeometry readGrid(ParamReader& reader) {
  unik::GridGeometry grid;
  reader.get("grid/width", &grid.width);
  reader.get("grid/height", &grid.height);
  reader.get("grid/cell_size", &grid.cell_size_m);
  reader.checkRange("grid/width", grid.width, 1, 1024);
  reader.checkRange("grid/height", grid.height, 1, 1024);
  reader.checkPositive("grid/cell_size", grid.cell_size_m);
  const std::string error = grid.validate();
  if (!error.empty()) reader.fail("grid", "is invalid: " + error);
  return grid;
}

unik::SensorModel readSensor(ParamReader& reader) {
  unik::SensorModel sensor;
  reader.get("sensor/fov_half_angle_deg", &sensor.fov.half_angle_deg);
  reader.get("sensor/max_range_cells", &sensor.fov.max_range_cells);
  // detection_* holds for targets and empty cells, empty_detection_* for empty cells alone.
  reader.get("sensor/detection_coefficient", &sensor.target_detection.coefficient);
  reader.get("sensor/detection_exponent", &sensor.target_detection.exponent);
  sensor.empty_detection = sensor.target_detection;
  reader.get("sensor/empty_detection_coefficient", &sensor.empty_detection.coefficient);
  reader.get("sensor/empty_detection_exponent", &sensor.empty_detection.exponent);
  reader.get("sensor/location_sigma_cells", &sensor.location.radial_sigma_cells);
  reader.get("sensor/report_threshold", &sensor.report_threshold);
  reader.checkRange("sensor/fov_half_angle_deg", sensor.fov.half_angle_deg, 1e-6, 180.0);
  reader.checkRange("sensor/max_range_cells", sensor.fov.max_range_cells, 1e-6, 1000.0);
  reader.checkPositive("sensor/detection_coefficient", sensor.target_detection.coefficient);
  reader.checkAtLeast("sensor/detection_exponent", sensor.target_detection.exponent, 0.0);
  reader.checkPositive("sensor/empty_detection_coefficient", sensor.empty_detection.coefficient);
  reader.checkAtLeast("sensor/empty_detection_exponent", sensor.empty_detection.exponent, 0.0);
  reader.checkAtLeast("sensor/location_sigma_cells", sensor.location.radial_sigma_cells, 0.0);
  if (!(sensor.report_threshold >= 0.0 && sensor.report_threshold < 1.0)) {
    reader.fail("sensor/report_threshold", "must be in [0, 1) (the detector's confidence threshold), got " +
                                               std::to_string(sensor.report_threshold));
  }
  if (const std::string error = sensor.validate(); !error.empty()) reader.fail("sensor", "is invalid: " + error);
  return sensor;
}

InferenceParams readInference(ParamReader& reader, const unik::GridGeometry& grid, const unik::SensorModel& sensor) {
  InferenceParams out;
  std::string method = unik::toString(out.method);
  reader.get("inference/method", &method);
  // Robots plan by Thompson sampling: only methods with a Thompson planner (not exact).
  if (!unik::parseInferenceMethod(method, &out.method) || !unik::hasThompsonPlanner(out.method)) {
    std::vector<std::string> names;
    for (unik::InferenceMethod m : unik::thompsonInferenceMethods()) names.push_back(unik::toString(m));
    reader.checkOneOf("inference/method", method, names);
  }

  // The filters model the robot's sensor (the location field keeps its own parameter).
  const double field_radial_cells = out.params.unik.field_radial_cells;
  out.params = unik::methodParamsForSensor(sensor, out.params);
  out.params.unik.field_radial_cells = field_radial_cells;
  unik::UnikParams& unik = out.params.unik;
  reader.get("inference/unik/prior_variance", &unik.prior_variance);
  reader.get("inference/unik/regularization", &unik.regularization);
  reader.get("inference/unik/detection_threshold", &unik.detection_threshold);
  reader.get("inference/unik/field_radial_cells", &unik.field_radial_cells);
  reader.get("inference/unik/field_angular_deg", &unik.field_angular_deg);
  std::string swap = unik::toString(unik.swap_weighting);
  reader.get("inference/unik/swap_weighting", &swap);
  unik.keep_square_root = unik::keepSquareRootByDefault(grid);
  reader.get("inference/unik/keep_square_root", &unik.keep_square_root);
  reader.get("inference/lu/constant_variance", &unik.constant_variance);
  reader.checkPositive("inference/unik/prior_variance", unik.prior_variance);
  reader.checkAtLeast("inference/unik/regularization", unik.regularization, 0.0);
  reader.checkRange("inference/unik/detection_threshold", unik.detection_threshold, 1e-9, 1.0);
  reader.checkAtLeast("inference/unik/field_radial_cells", unik.field_radial_cells, 0.0);
  reader.checkRange("inference/unik/field_angular_deg", unik.field_angular_deg, 0.0, 180.0);
  if (!unik::parseSwapWeighting(swap, &unik.swap_weighting)) {
    reader.checkOneOf("inference/unik/swap_weighting", swap,
                      {unik::toString(unik::SwapWeighting::kUniform),
                       unik::toString(unik::SwapWeighting::kRadialGaussian)});
  }
  reader.checkPositive("inference/lu/constant_variance", unik.constant_variance);
  // occupancy: the sensor's model (target and empty-cell noise, r_u, from
  // methodParamsForSensor above); the LCM estimator config carries them.
  unik::OccupancyParams& occupancy = out.params.occupancy;
  reader.get("inference/occupancy/prior_probability", &occupancy.prior_probability);
  reader.checkRange("inference/occupancy/prior_probability", occupancy.prior_probability, 1e-9, 1.0 - 1e-9);
  // robust: occupancy's parameters with a clutter share and a miss floor.
  unik::RowRobustness& robust = out.params.robust;
  reader.get("inference/robust/false_alarm", &robust.false_alarm);
  reader.get("inference/robust/miss", &robust.miss);
  reader.checkRange("inference/robust/false_alarm", robust.false_alarm, 0.0, 0.5);
  reader.checkRange("inference/robust/miss", robust.miss, 0.0, 0.5);

  unik::NatsParams& nats = out.params.nats;
  reader.get("inference/nats/a", &nats.a);
  reader.get("inference/nats/b", &nats.b);
  reader.get("inference/nats/em_iterations", &nats.em_iterations);
  reader.get("inference/nats/initial_gamma", &nats.initial_gamma);
  reader.checkAtLeast("inference/nats/a", nats.a, 0.0);
  reader.checkPositive("inference/nats/b", nats.b);
  reader.checkRange("inference/nats/em_iterations", nats.em_iterations, 1, 10000);
  reader.checkPositive("inference/nats/initial_gamma", nats.initial_gamma);
  return out;
}

void readRobotInTeam(ParamReader& reader, int* robot_id, int* team_size, int min_robot_id,
                     bool team_size_required) {
  if (team_size_required) {
    reader.require("team_size", team_size);
  } else {
    reader.get("team_size", team_size);
  }
  reader.checkRange("team_size", *team_size, 1, 1024);
  reader.require("robot_id", robot_id);
  reader.checkRange("robot_id", *robot_id, min_robot_id, *team_size - 1);
}

namespace {

void finish(ParamReader& reader, const unik::MethodParams& params, const std::string& group) {
  const std::string error = params.validate();
  if (!error.empty()) reader.fail(group, "is invalid: " + error);
}

}  // namespace

unik::DeclarationParams readDeclaration(ParamReader& reader) {
  unik::DeclarationParams p;
  reader.get("mission/declare_delta", &p.delta);
  reader.getInRange("mission/declare_persist", &p.persist, 1, 100000);
  if (!(p.delta > 0.0 && p.delta < 0.5)) {
    reader.fail("mission/declare_delta", "= " + std::to_string(p.delta) + " is outside (0, 0.5)");
  }
  return p;
}

EstimatorParams loadEstimatorParams(ParamReader& reader) {
  EstimatorParams p;
  readRobotInTeam(reader, &p.robot_id, &p.team_size, -1, true);
  p.grid = readGrid(reader);
  p.sensor = readSensor(reader);
  p.inference = readInference(reader, p.grid, p.sensor);
  p.declaration = readDeclaration(reader);
  reader.get("estimator/frame_id", &p.frame_id);
  reader.get("estimator/warn_period", &p.warn_period_s);
  reader.get("estimator/no_publisher_warning", &p.no_publisher_warning_s);
  reader.get("estimator/publish_heatmap", &p.publish_heatmap);
  reader.get("estimator/durable_log/path", &p.durable_log);
  reader.get("estimator/durable_log/sync", &p.durable_log_sync);
  reader.get("estimator/durable_log/key_file", &p.durable_log_key_file);
  reader.get("estimator/durable_log/mission_file", &p.durable_log_mission_file);
  reader.get("estimator/durable_log/robot_key_file", &p.durable_log_robot_key_file);
  reader.get("estimator/durable_log/roster_file", &p.durable_log_roster_file);
  reader.get("estimator/final_belief", &p.final_belief_csv);
  if (p.durable_log.empty() && !p.durable_log_key_file.empty()) {
    reader.fail("estimator/durable_log/key_file", "is set but estimator/durable_log/path is empty");
  }
  if (p.durable_log_key_file.empty() != p.durable_log_mission_file.empty()) {
    reader.fail("estimator/durable_log/mission_file",
                "and estimator/durable_log/key_file go together: a signed log is signed for one mission");
  }
  if (p.durable_log_key_file.empty() != p.durable_log_robot_key_file.empty() ||
      p.durable_log_key_file.empty() != p.durable_log_roster_file.empty()) {
    reader.fail("estimator/durable_log/robot_key_file",
                "and estimator/durable_log/roster_file go with estimator/durable_log/key_file: a signed log holds "
                "own measurements signed with this robot's key and teammates' with theirs");
  }
  if (p.frame_id.empty()) reader.fail("estimator/frame_id", "must not be empty");
  reader.checkAtLeast("estimator/warn_period", p.warn_period_s, 0.0);
  reader.checkAtLeast("estimator/no_publisher_warning", p.no_publisher_warning_s, 0.0);
  p.measurements = readTopic(reader, "estimator/subscribers/measurements", p.measurements);
  p.team_measurements = readTopic(reader, "estimator/subscribers/team_measurements", p.team_measurements);
  p.operator_observations =
      readTopic(reader, "estimator/subscribers/operator_observations", p.operator_observations);
  p.belief = readTopic(reader, "estimator/publishers/belief", p.belief);
  p.heatmap = readTopic(reader, "estimator/publishers/belief_heatmap", p.heatmap);
  p.integrated = readTopic(reader, "estimator/publishers/integrated_measurements", p.integrated);
  reader.getNonEmpty("estimator/services/integrated_log", &p.integrated_log_service);
  finish(reader, p.inference.params, "inference");
  return p;
}

PlannerParams loadPlannerParams(ParamReader& reader) {
  PlannerParams p;
  readRobotInTeam(reader, &p.robot_id, &p.team_size, 0, true);
  reader.getInRange("seed", &p.seed, 0, std::numeric_limits<int>::max());
  p.grid = readGrid(reader);
  p.sensor = readSensor(reader);
  p.inference = readInference(reader, p.grid, p.sensor);
  std::string algorithm = "ts";
  reader.get("planner/algorithm", &algorithm);
  reader.checkOneOf("planner/algorithm", algorithm, {"ts", "random"});
  unik::parsePolicy(algorithm, &p.policy);
  unik::PlanningParams& planning = p.inference.params.planning;
  planning.travel_penalty = 0.01;
  reader.get("planner/travel_penalty", &planning.travel_penalty);
  reader.get("planner/max_travel_cells", &planning.max_travel_cells);
  reader.checkAtLeast("planner/travel_penalty", planning.travel_penalty, 0.0);
  reader.checkAtLeast("planner/max_travel_cells", planning.max_travel_cells, 0.0);
  std::string lookahead = unik::toString(p.inference.params.ts_unik.lookahead);
  reader.get("planner/lookahead", &lookahead);
  if (!unik::parseLookaheadNoise(lookahead, &p.inference.params.ts_unik.lookahead)) {
    reader.checkOneOf("planner/lookahead", lookahead,
                      {unik::toString(unik::LookaheadNoise::kDetectionOnly),
                       unik::toString(unik::LookaheadNoise::kSampleDetections)});
  }
  reader.get("planner/nats_signal", &p.inference.params.nats_ts.signal);
  reader.checkPositive("planner/nats_signal", p.inference.params.nats_ts.signal);
  reader.getAtLeast("planner/belief_wait_timeout", &p.belief_wait_timeout_s, 0.0);
  reader.getNonEmpty("planner/frame_id", &p.frame_id);
  reader.getAtLeast("planner/no_publisher_warning", &p.no_publisher_warning_s, 0.0);
  reader.getAtLeast("planner/service_timeout", &p.service_timeout_s, 0.0);
  p.robot_state = readTopic(reader, "planner/subscribers/robot_state", p.robot_state);
  p.operator_commands = readTopic(reader, "planner/subscribers/operator_commands", p.operator_commands);
  p.integrated = readTopic(reader, "planner/subscribers/integrated_measurements", p.integrated);
  p.action = readTopic(reader, "planner/publishers/action", p.action);
  p.goal = readTopic(reader, "planner/publishers/goal", p.goal);
  reader.getNonEmpty("planner/services/integrated_log", &p.integrated_log_service);
  finish(reader, p.inference.params, "planner");
  return p;
}

WorldParams loadWorldParams(ParamReader& reader) {
  WorldParams p;
  reader.require("agents", &p.agents);
  reader.checkRange("agents", p.agents, 1, 1024);
  reader.getInRange("world/robot_id", &p.robot_id, -1, p.agents - 1);
  reader.getInRange("seed", &p.seed, 0, std::numeric_limits<int>::max());
  p.grid = readGrid(reader);
  p.sensor = readSensor(reader);
  reader.getInRange("world/targets", &p.targets, 0, p.grid.cellCount());
  reader.get("world/speed", &p.speed_mps);
  reader.checkPositive("world/speed", p.speed_mps);
  reader.getAtLeast("world/sensing_duration", &p.sensing_duration_s, 0.0);
  reader.getAtLeast("world/time_scale", &p.time_scale, 0.0);
  reader.get("world/lockstep", &p.lockstep);
  reader.get("world/wait_for_robot_beliefs", &p.wait_for_robot_beliefs);
  reader.get("world/extra_belief_topics", &p.extra_belief_topics);
  reader.getInRange("world/max_measurements", &p.max_measurements, 0, std::numeric_limits<int>::max());
  reader.getAtLeast("world/start_delay", &p.start_delay_s, 0.0);
  reader.getInRange("world/tf_rate", &p.tf_rate_hz, 0.1, 1000.0);
  reader.getInRange("world/marker_rate", &p.marker_rate_hz, 0.0, 100.0);
  reader.get("world/stall_warning", &p.stall_warning_s);
  reader.checkPositive("world/stall_warning", p.stall_warning_s);
  reader.get("world/resend_period", &p.resend_period_s);
  reader.checkPositive("world/resend_period", p.resend_period_s);
  reader.getAtLeast("world/warn_period", &p.warn_period_s, 0.0);
  reader.get("world/frames/map", &p.map_frame);
  reader.get("world/frames/robot_prefix", &p.robot_prefix);
  reader.get("world/frames/base_link", &p.base_frame);
  reader.get("world/frames/camera", &p.camera_frame);
  reader.get("world/frames/camera_optical", &p.camera_optical_frame);
  for (const auto& [key, value] :
       {std::pair<const char*, const std::string*>{"world/frames/map", &p.map_frame},
        {"world/frames/robot_prefix", &p.robot_prefix},
        {"world/frames/base_link", &p.base_frame},
        {"world/frames/camera", &p.camera_frame},
        {"world/frames/camera_optical", &p.camera_optical_frame}}) {
    if (value->empty()) reader.fail(key, "must not be empty");
  }
  reader.get("world/camera/x", &p.camera_x_m);
  reader.get("world/camera/z", &p.camera_z_m);
  p.action = readTopic(reader, "world/subscribers/action", p.action);
  p.belief = readTopic(reader, "world/subscribers/belief", p.belief);
  p.measurements = readTopic(reader, "world/publishers/measurements", p.measurements);
  p.robot_state = readTopic(reader, "world/publishers/robot_state", p.robot_state);
  p.ground_truth = readTopic(reader, "world/publishers/ground_truth", p.ground_truth);
  p.ground_truth_markers = readTopic(reader, "world/publishers/ground_truth_markers", p.ground_truth_markers);
  p.robot_markers = readTopic(reader, "world/publishers/robot_markers", p.robot_markers);
  reader.get("world/sensor", &p.sensor_mode);
  reader.checkOneOf("world/sensor", p.sensor_mode, {"simulated", "camera"});
  readSimCamera(reader, "world", &p.camera);
  if (p.sensor_mode == "camera") reader.checkRange("world/camera/z", p.camera_z_m, 0.01, 99.0);
  return p;
}

void readSimCamera(ParamReader& reader, const std::string& ns, SimCameraParams* camera) {
  reader.get(ns + "/camera/width", &camera->width_px);
  reader.get(ns + "/camera/height", &camera->height_px);
  reader.get(ns + "/camera/hfov", &camera->hfov_deg);
  reader.get(ns + "/camera/video", &camera->video);
  reader.get(ns + "/camera/model_dir", &camera->model_dir);
  reader.get(ns + "/camera/check_sprites", &camera->check_sprites);
  reader.getInRange(ns + "/camera/trees", &camera->trees_per_ha, 0.0, 2000.0);
  reader.getInRange(ns + "/camera/lighting_variation", &camera->lighting_variation, 0.0, 1.0);
  reader.getInRange(ns + "/camera/terrain", &camera->terrain_m, 0.0, unik::kMaxTerrainAmplitudeM);
  reader.checkRange(ns + "/camera/width", camera->width_px, 32, 8192);
  reader.checkRange(ns + "/camera/height", camera->height_px, 32, 8192);
  reader.checkRange(ns + "/camera/hfov", camera->hfov_deg, 1.5, 169.5);
  camera->image = readTopic(reader, ns + "/publishers/camera_image", camera->image);
  camera->depth = readTopic(reader, ns + "/publishers/camera_depth", camera->depth);
  camera->info = readTopic(reader, ns + "/publishers/camera_info", camera->info);
}

const std::vector<std::string>& estimatorGroups() {
  static const std::vector<std::string> groups{"grid", "sensor", "inference", "mission", "estimator"};
  return groups;
}

const std::vector<std::string>& plannerGroups() {
  static const std::vector<std::string> groups{"grid", "sensor", "inference", "planner"};
  return groups;
}

const std::vector<std::string>& worldGroups() {
  static const std::vector<std::string> groups{"grid", "sensor", "world"};
  return groups;
}

}  // namespace unik::node
