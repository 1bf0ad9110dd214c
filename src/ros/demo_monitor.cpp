#include "unik_search/ros/demo_monitor.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

#include "unik_search/core/estimator.hpp"

namespace unik_ros {

MonitorParams loadMonitorParams(ParamReader& reader) {
  MonitorParams p;
  reader.require("agents", &p.agents);
  reader.checkRange("agents", p.agents, 1, 1024);
  reader.require("targets", &p.targets);
  reader.checkRange("targets", p.targets, 0, 1 << 20);
  reader.get("seed", &p.seed);
  reader.checkRange("seed", p.seed, 0, std::numeric_limits<int>::max());
  reader.get("max_measurements", &p.max_measurements);
  reader.checkRange("max_measurements", p.max_measurements, 1, std::numeric_limits<int>::max());
  reader.get("out_dir", &p.out_dir);
  if (p.out_dir.empty()) reader.fail("out_dir", "is required");
  reader.get("belief_topic", &p.belief_topic);
  reader.get("ground_truth_topic", &p.ground_truth_topic);
  reader.get("team_topic", &p.team_topic);
  reader.get("progress_period", &p.progress_period_s);
  reader.checkPositive("progress_period", p.progress_period_s);
  reader.get("timeout", &p.timeout_s);
  reader.checkAtLeast("timeout", p.timeout_s, 0.0);
  reader.get("stall_timeout", &p.stall_timeout_s);
  reader.checkAtLeast("stall_timeout", p.stall_timeout_s, 0.0);
  return p;
}

namespace {

MonitorParams load(const ros::NodeHandle& private_nh) {
  ParamReader reader(private_nh);
  return loadMonitorParams(reader);
}

template <class Range>
std::string jsonArray(const Range& values) {
  std::ostringstream out;
  out << '[';
  bool first = true;
  for (const auto& v : values) {
    out << (first ? "" : ", ") << v;
    first = false;
  }
  out << ']';
  return out.str();
}

std::string jsonNumbers(const Eigen::VectorXd& values) {
  std::ostringstream out;
  out.precision(17);
  out << '[';
  for (Eigen::Index i = 0; i < values.size(); ++i) {
    out << (i ? ", " : "") << (std::isfinite(values[i]) ? values[i] : 0.0);
  }
  out << ']';
  return out.str();
}

}  // namespace

DemoMonitor::DemoMonitor(ros::NodeHandle& private_nh)
    : params_(load(private_nh)), start_(ros::WallTime::now()), last_progress_(start_) {
  belief_sub_ = nh_.subscribe(params_.belief_topic, 100, &DemoMonitor::onBelief, this);
  truth_sub_ = nh_.subscribe(params_.ground_truth_topic, 1, &DemoMonitor::onGroundTruth, this);
  team_sub_ = nh_.subscribe(params_.team_topic, 10000, &DemoMonitor::onMeasurement, this);
  progress_timer_ = nh_.createWallTimer(ros::WallDuration(params_.progress_period_s),
                                        [this](const ros::WallTimerEvent&) { printProgress(false); });
  if (params_.timeout_s > 0.0) {
    timeout_timer_ = nh_.createWallTimer(
        ros::WallDuration(params_.timeout_s),
        [this](const ros::WallTimerEvent&) {
          finish(false, "timed out after " + std::to_string(static_cast<int>(params_.timeout_s)) + " s");
        },
        true);
  }
  if (params_.stall_timeout_s > 0.0) {
    stall_timer_ = nh_.createWallTimer(ros::WallDuration(1.0), [this](const ros::WallTimerEvent&) { checkStall(); });
  }
}

void DemoMonitor::checkStall() {
  const uint32_t count = belief_ ? belief_->measurementsIntegrated() : 0;
  const ros::WallTime now = ros::WallTime::now();
  if (count != last_count_) {
    last_count_ = count;
    last_progress_ = now;
  } else if ((now - last_progress_).toSec() >= params_.stall_timeout_s) {
    finish(false, "no new measurement for " + std::to_string(static_cast<int>(params_.stall_timeout_s)) +
                      " s: the team is stuck (the world's log says what it waits for)");
  }
}

void DemoMonitor::onBelief(const unik_search::Belief::ConstPtr& msg) {
  if (finished_) return;  // the team runs on while the outputs are written: keep the final belief
  BeliefState state;
  std::string error;
  if (!fromMessage(*msg, &state, &error)) {
    ROS_WARN("ignoring a malformed belief on %s: %s", belief_sub_.getTopic().c_str(), error.c_str());
    return;
  }
  // Beliefs arrive in order; keep the latest.
  if (belief_ && state.measurementsIntegrated() < belief_->measurementsIntegrated()) return;
  belief_ = std::move(state);
  if (!first_measurement_ && belief_->measurementsIntegrated() > 0) first_measurement_ = ros::WallTime::now();
  evaluate();
}

void DemoMonitor::onGroundTruth(const unik_search::GroundTruth::ConstPtr& msg) {
  unik::World world;
  std::vector<int> starts;
  if (!fromMessage(*msg, &world, &starts)) {
    ROS_WARN("ignoring a malformed ground truth on %s", truth_sub_.getTopic().c_str());
    return;
  }
  world_ = std::move(world);
  start_cells_ = std::move(starts);
  evaluate();
}

void DemoMonitor::onMeasurement(const unik_search::Measurement::ConstPtr& msg) {
  Action& a = actions_[msg->robot_id][msg->sequence];
  a.sequence = msg->sequence;
  a.cell = msg->action.cell;
  a.heading = msg->action.heading;
  a.fov.assign(msg->cells.begin(), msg->cells.end());
}

void DemoMonitor::evaluate() {
  if (finished_ || !belief_ || !world_) return;
  if (unik::fullRecovery(belief_->mean, world_->targets)) {
    finish(true, "the team's belief recovered every target");
  } else if (belief_->measurementsIntegrated() >= static_cast<uint32_t>(params_.max_measurements)) {
    finish(false, "the budget of " + std::to_string(params_.max_measurements) + " measurements is spent");
  }
}

void DemoMonitor::printProgress(bool final_line) {
  if (finished_ && !final_line) return;
  const double t = (ros::WallTime::now() - start_).toSec();
  std::ostringstream line;
  line.setf(std::ios::fixed);
  line.precision(1);
  line << "[demo] " << t << " s  ";
  if (!belief_) {
    line << "waiting for the team's belief on " << belief_sub_.getTopic();
  } else {
    line << "measurements " << belief_->measurementsIntegrated() << "/" << params_.max_measurements << " (";
    for (size_t r = 0; r < belief_->measurements_per_robot.size(); ++r) {
      line << (r ? " " : "") << "robot_" << r << ":" << belief_->measurements_per_robot[r];
    }
    line << ")";
    if (world_) {
      int hits = 0;
      for (int cell : belief_->support) hits += world_->isTarget(cell) ? 1 : 0;
      line << "  targets recovered " << hits << "/" << world_->targets.size();
      const int wrong = static_cast<int>(belief_->support.size()) - hits;
      if (wrong > 0) line << " (+" << wrong << " false)";
    }
  }
  std::printf("%s\n", line.str().c_str());
  std::fflush(stdout);
}

void DemoMonitor::finalize() {
  if (!finished_) finish(false, "interrupted");
  complete();  // no-op when already written
}

size_t DemoMonitor::actionsRecorded() const {
  size_t n = 0;
  for (const auto& [robot, actions] : actions_) n += actions.size();
  return n;
}

void DemoMonitor::finish(bool recovered, const std::string& why) {
  if (finished_) return;
  finished_ = true;
  recovered_ = recovered;
  wall_s_ = (ros::WallTime::now() - start_).toSec();
  printProgress(true);
  std::printf("[demo] %s\n", why.c_str());
  const uint32_t taken = belief_ ? belief_->measurementsIntegrated() : 0;
  if (first_measurement_ && taken > 1) {
    // Rate over the search itself, start-up excluded: one decision per measurement.
    const double seconds = (ros::WallTime::now() - *first_measurement_).toSec();
    std::printf("[demo] %u measurements, %.2f s from the first to the last: %.1f decisions/s per robot\n", taken,
                seconds, (taken - 1) / std::max(seconds, 1e-9) / params_.agents);
  }
  std::fflush(stdout);
  finish_requested_ = ros::WallTime::now();
  if (!ros::ok()) return;
  drain_timer_ = nh_.createWallTimer(ros::WallDuration(0.05), [this](const ros::WallTimerEvent&) {
    const uint32_t expected = belief_ ? belief_->measurementsIntegrated() : 0;
    if (actionsRecorded() >= expected || (ros::WallTime::now() - finish_requested_).toSec() > 1.0) {
      complete();
    }
  });
}

void DemoMonitor::complete() {
  if (written_) return;
  written_ = true;
  drain_timer_.stop();
  exit_code_ = writeOutputs(recovered_) ? (recovered_ ? kMonitorRecovered : kMonitorNotRecovered)
                                        : kMonitorOutputFailed;
  ros::shutdown();
}

bool DemoMonitor::writeOutputs(bool recovered) const {
  const uint32_t measurements = belief_ ? belief_->measurementsIntegrated() : 0;
  std::vector<uint32_t> per_robot(static_cast<size_t>(params_.agents), 0);
  if (belief_) {
    for (size_t r = 0; r < per_robot.size() && r < belief_->measurements_per_robot.size(); ++r) {
      per_robot[r] = belief_->measurements_per_robot[r];
    }
  }
  char wall[32];
  std::snprintf(wall, sizeof(wall), "%.3f", wall_s_);
  const std::string summary_path = params_.out_dir + "/summary.json";
  {
    std::ofstream out(summary_path);
    out << "{\"recovered\": " << (recovered ? "true" : "false") << ", \"measurements\": " << measurements
        << ", \"measurements_per_robot\": " << jsonArray(per_robot) << ", \"agents\": " << params_.agents
        << ", \"targets\": " << params_.targets << ", \"seed\": " << params_.seed << ", \"wall_s\": " << wall
        << "}\n";
    if (!out) {
      std::fprintf(stderr, "[demo] error: cannot write %s\n", summary_path.c_str());
      return false;
    }
  }
  const std::string state_path = params_.out_dir + "/final_state.json";
  std::ofstream out(state_path);
  out << "{\n";
  if (belief_) {
    out << "  \"grid\": {\"width\": " << belief_->grid.width << ", \"height\": " << belief_->grid.height
        << ", \"cell_size\": " << belief_->grid.cell_size_m << "},\n";
    out << "  \"method\": \"" << belief_->method << "\",\n";
    out << "  \"mean\": " << jsonNumbers(belief_->mean) << ",\n";
    out << "  \"variance\": " << jsonNumbers(belief_->variance) << ",\n";
    out << "  \"support\": " << jsonArray(belief_->support) << ",\n";
  }
  out << "  \"targets\": " << (world_ ? jsonArray(world_->targets) : "[]") << ",\n";
  out << "  \"recovered\": " << (recovered ? "true" : "false") << ",\n";
  out << "  \"measurements\": " << measurements << ",\n";
  out << "  \"robots\": [";
  for (int r = 0; r < params_.agents; ++r) {
    out << (r ? "," : "") << "\n    {\"id\": " << r << ", \"start_cell\": "
        << (r < static_cast<int>(start_cells_.size()) ? start_cells_[r] : -1) << ", \"actions\": [";
    const auto it = actions_.find(r);
    if (it != actions_.end()) {
      bool first = true;
      for (const auto& [sequence, a] : it->second) {
        out << (first ? "" : ", ") << "{\"sequence\": " << sequence << ", \"cell\": " << a.cell
            << ", \"heading\": " << a.heading << ", \"fov\": " << jsonArray(a.fov) << "}";
        first = false;
      }
    }
    out << "]}";
  }
  out << "\n  ]\n}\n";
  if (!out) {
    std::fprintf(stderr, "[demo] error: cannot write %s\n", state_path.c_str());
    return false;
  }
  return true;
}

}  // namespace unik_ros
