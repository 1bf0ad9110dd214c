#include "unik_search/ros/demo_monitor.hpp"

#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include <unik_search/GetIntegrated.h>

#include "unik_search/core/estimator.hpp"
#include "unik_search/core/belief_tracker.hpp"

namespace unik::node {

MonitorParams loadMonitorParams(ParamReader& reader) {
  MonitorParams p;
  reader.require("agents", &p.agents);
  reader.checkRange("agents", p.agents, 1, 1024);
  reader.require("targets", &p.targets);
  reader.checkRange("targets", p.targets, 0, 1 << 20);
  reader.getInRange("seed", &p.seed, 0, std::numeric_limits<int>::max());
  reader.getInRange("max_measurements", &p.max_measurements, 1, std::numeric_limits<int>::max());
  reader.get("out_dir", &p.out_dir);
  if (p.out_dir.empty()) reader.fail("out_dir", "is required");
  reader.get("belief_topic", &p.belief_topic);
  reader.get("ground_truth_topic", &p.ground_truth_topic);
  reader.get("integrated_log", &p.integrated_log);
  reader.get("estimator_params", &p.estimator_params);
  reader.get("progress_period", &p.progress_period_s);
  reader.checkPositive("progress_period", p.progress_period_s);
  reader.getAtLeast("timeout", &p.timeout_s, 0.0);
  reader.getAtLeast("stall_timeout", &p.stall_timeout_s, 0.0);
  reader.get("mission_states", &p.mission_states);
  reader.get("stop_at", &p.stop_at);
  if (p.stop_at != "recovery" && p.stop_at != "declaration") {
    reader.fail("stop_at", "'" + p.stop_at + "' is neither recovery nor declaration");
  }
  return p;
}

namespace {

volatile std::sig_atomic_t interrupt_requested = 0;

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
  for (int j = 0; j < params_.agents; ++j) {
    robot_belief_subs_.push_back(
        nh_.subscribe("/robot_" + std::to_string(j) + "/belief", 10, &DemoMonitor::onRobotBelief, this));
  }
  if (params_.mission_states) {
    for (int j = 0; j < params_.agents; ++j) {
      mission_subs_.push_back(nh_.subscribe("/robot_" + std::to_string(j) + "/mission_state", 10,
                                            &DemoMonitor::onMissionState, this));
    }
  }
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
  interrupt_timer_ = nh_.createWallTimer(ros::WallDuration(0.05), [this](const ros::WallTimerEvent&) {
    if (interrupt_requested) finish(false, "interrupted");
  });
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

void DemoMonitor::onRobotBelief(const unik_search::Belief::ConstPtr& msg) {
  if (finished_ || declaration_ || !msg->declared) return;
  declaration_ = Declaration{msg->robot_id, msg->measurements_at_declaration,
                             std::vector<int>(msg->support.begin(), msg->support.end())};
  std::printf("[demo] robot %d declared the search complete after %u measurements (P(done) %.4f, %zu targets "
              "reported)\n",
              msg->robot_id, msg->measurements_at_declaration, msg->probability_done, msg->support.size());
  std::fflush(stdout);
  evaluate();
}

bool DemoMonitor::declarationCorrect() const {
  return declaration_ && world_ && unik::supportMatches(declaration_->support, world_->targets);
}

void DemoMonitor::evaluate() {
  if (finished_ || !world_) return;
  const bool declaration_ends = params_.stop_at == "declaration";
  // The team's recovery by the method's own rule (its support).
  const bool recovered = belief_ && unik::supportMatches(belief_->support, world_->targets);
  if (declaration_ends && declaration_) {
    finish(recovered, "robot " + std::to_string(declaration_->robot) + " declared the search complete (" +
                          (declarationCorrect() ? "right" : "wrong") + " by the ground truth)");
  } else if (!declaration_ends && recovered) {
    finish(true, "the team's belief recovered every target");
  } else if (belief_ && belief_->measurementsIntegrated() >= static_cast<uint32_t>(params_.max_measurements)) {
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

void DemoMonitor::requestInterrupt() { interrupt_requested = 1; }

void DemoMonitor::finalize() {
  if (!finished_) finish(false, "interrupted");
}

bool DemoMonitor::replay(bool* recovered, std::string* error) {
  if (!world_) {
    *error = "no ground truth received";
    return false;
  }
  EstimatorParams observer;
  try {
    ParamReader reader{ros::NodeHandle(params_.estimator_params)};
    observer = loadEstimatorParams(reader);
  } catch (const ParamError& e) {
    *error = std::string("the observer's parameters: ") + e.what();
    return false;
  }
  ros::ServiceClient client = nh_.serviceClient<unik_search::GetIntegrated>(params_.integrated_log);
  unik_search::GetIntegrated srv;
  if (!client.waitForExistence(ros::Duration(5.0)) || !client.call(srv)) {
    *error = "the service " + client.getService() + " did not answer";
    return false;
  }
  BeliefTracker tracker(-1, observer.team_size, observer.grid, observer.sensor.fov, observer.inference);
  std::map<int, std::vector<Action>> actions;
  *recovered = false;
  for (const unik_search::Measurement& msg : srv.response.measurements) {
    if (tracker.integrated() >= static_cast<uint32_t>(params_.max_measurements)) break;
    unik::Measurement m;
    fromMessage(msg, &m);
    if (tracker.offer(m, msg.boot_epoch).verdict != Verdict::kAccepted) continue;
    actions[m.agent_id].push_back({m.sequence, m.action.cell, static_cast<int>(m.action.heading), m.cells});
    if (unik::fullRecovery(tracker.estimator(), world_->targets)) {
      *recovered = true;
      break;
    }
  }
  belief_ = tracker.state();
  actions_ = std::move(actions);
  return true;
}

void DemoMonitor::onMissionState(const unik_search::MissionState::ConstPtr& msg) {
  missions_[msg->robot_id] = msg;
}

void DemoMonitor::finish(bool recovered, const std::string& why) {
  if (finished_) return;
  finished_ = true;
  wall_s_ = (ros::WallTime::now() - start_).toSec();
  std::string error;
  if (ros::ok() && replay(&recovered, &error)) {
    printProgress(true);
  } else {
    printProgress(true);
    if (!error.empty()) std::printf("[demo] warning: outputs from the live belief only (%s)\n", error.c_str());
  }
  std::printf("[demo] %s\n", why.c_str());
  const uint32_t taken = belief_ ? belief_->measurementsIntegrated() : 0;
  if (first_measurement_ && taken > 1) {
    // Rate over the search itself, start-up excluded: one decision per measurement.
    const double seconds = (ros::WallTime::now() - *first_measurement_).toSec();
    std::printf("[demo] %u measurements, %.2f s from the first to the end: %.1f decisions/s per robot\n", taken,
                seconds, (taken - 1) / std::max(seconds, 1e-9) / params_.agents);
  }
  std::fflush(stdout);
  const bool success = params_.stop_at == "declaration" ? declarationCorrect() : recovered;
  exit_code_ = writeOutputs(recovered) ? (success ? kMonitorRecovered : kMonitorNotRecovered) : kMonitorOutputFailed;
  written_ = true;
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
        << ", \"stop_at\": \"" << params_.stop_at << "\", \"declared\": " << (declaration_ ? "true" : "false")
        << ", \"declaring_robot\": " << (declaration_ ? declaration_->robot : -1)
        << ", \"measurements_at_declaration\": " << (declaration_ ? declaration_->measurements : 0)
        << ", \"correct_at_declaration\": " << (!declaration_ ? "null" : declarationCorrect() ? "true" : "false");
    if (params_.mission_states) {
      // The executives' counts: every measurement comes from an arrival.
      uint32_t arrivals = 0, aborted = 0, rejected = 0, timed_out = 0;
      std::set<int> unreachable;
      std::vector<std::vector<int>> per_robot_unreachable(static_cast<size_t>(params_.agents));
      for (const auto& [robot, m] : missions_) {
        arrivals += m->arrivals;
        aborted += m->goals_aborted;
        rejected += m->goals_rejected;
        timed_out += m->goals_timed_out;
        unreachable.insert(m->unreachable_cells.begin(), m->unreachable_cells.end());
        if (robot >= 0 && robot < params_.agents) per_robot_unreachable[robot] = m->unreachable_cells;
      }
      out << ", \"arrivals\": " << arrivals << ", \"goals_aborted\": " << aborted
          << ", \"goals_rejected\": " << rejected << ", \"goals_timed_out\": " << timed_out
          << ", \"unreachable_cells\": " << jsonArray(unreachable) << ", \"unreachable_cells_per_robot\": [";
      for (size_t r = 0; r < per_robot_unreachable.size(); ++r) {
        out << (r ? ", " : "") << jsonArray(per_robot_unreachable[r]);
      }
      out << "], \"executives_heard\": " << missions_.size();
    }
    out << "}\n";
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
      for (const Action& a : it->second) {
        out << (first ? "" : ", ") << "{\"sequence\": " << a.sequence << ", \"cell\": " << a.cell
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

}  // namespace unik::node
