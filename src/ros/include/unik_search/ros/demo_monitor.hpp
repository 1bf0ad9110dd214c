#pragma once
// demo_monitor_node: watches a simulated team for scripts/demo. Prints
// progress from the team's (observer's) belief, stops when it recovers every
// target or the budget is spent, and writes DIR/summary.json and
// DIR/final_state.json (final belief, robot paths, FOVs, true targets, for
// scripts/plot_belief.py).
//
// The outputs do not depend on when this node connected: at the end it
// replays the observer's integration log (its integrated_log service) and
// reports the first measurement at which the team's belief recovered.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <ros/ros.h>
#include <unik_search/Belief.h>
#include <unik_search/GroundTruth.h>
#include <unik_search/MissionState.h>

#include "unik_search/core/world.hpp"
#include "unik_search/ros/conversions.hpp"
#include "unik_search/ros/params.hpp"

namespace unik::node {

struct MonitorParams {
  int agents = 1;
  int targets = 0;
  int seed = 0;
  int max_measurements = 800;
  std::string out_dir;                                    // required
  std::string belief_topic = "/team/belief";              // the team's (observer's) belief
  std::string ground_truth_topic = "/ground_truth";
  std::string integrated_log = "/team/integrated_log";    // the observer's history
  std::string estimator_params = "/team/estimator";       // the observer's parameters, for the replay
  double progress_period_s = 2.0;                         // [s] wall time between progress lines
  double timeout_s = 0.0;                                 // [s] wall; 0: none
  double stall_timeout_s = 60.0;                          // [s] wall without a new measurement; 0: none
  // Also follow each robot's executive (/robot_<j>/mission_state; scripts/demo
  // --base sim): summary.json adds arrivals, goals_aborted, unreachable_cells.
  bool mission_states = false;
  // When the run ends (besides the budget, a stall, the timeout): "recovery",
  // the team's belief recovers every target (judged by the ground truth), or
  // "declaration", the first robot whose own belief declares the search
  // complete (/robot_<j>/belief declared; mission/declare_delta), judged
  // against the ground truth afterwards.
  std::string stop_at = "recovery";
};
// agents, targets, seed, max_measurements, out_dir, belief_topic,
// ground_truth_topic, integrated_log, estimator_params, progress_period,
// timeout, stall_timeout, mission_states, stop_at.
MonitorParams loadMonitorParams(ParamReader& reader);

// Exit status of the monitor: 0 recovered (stop_at declaration: declared and
// right), 1 not, 3 output not written.
constexpr int kMonitorRecovered = 0;
constexpr int kMonitorNotRecovered = 1;
constexpr int kMonitorOutputFailed = 3;

class DemoMonitor {
 public:
  explicit DemoMonitor(ros::NodeHandle& private_nh);
  // Async-signal-safe: asks the monitor to stop as interrupted (its SIGINT /
  // SIGTERM handler); it then still replays the log and writes its outputs.
  static void requestInterrupt();
  // After ros::spin() returns: writes the outputs if that has not happened.
  void finalize();
  // Valid after finalize().
  int exitCode() const { return exit_code_; }

 private:
  struct Action {
    uint64_t sequence = 0;
    int cell = 0;
    int heading = 0;
    std::vector<int> fov;
  };

  void onBelief(const unik_search::Belief::ConstPtr& msg);
  void onRobotBelief(const unik_search::Belief::ConstPtr& msg);
  void onGroundTruth(const unik_search::GroundTruth::ConstPtr& msg);
  void onMissionState(const unik_search::MissionState::ConstPtr& msg);
  void evaluate();
  void checkStall();
  void printProgress(bool final_line);
  // Ends the run: replays the observer's log, writes the outputs, shuts down.
  void finish(bool recovered, const std::string& why);
  // Rebuilds the team's belief from the observer's log up to its first full
  // recovery (or the budget). False when the log or parameters are unavailable.
  bool replay(bool* recovered, std::string* error);
  bool writeOutputs(bool recovered) const;

  MonitorParams params_;
  ros::NodeHandle nh_;
  ros::WallTime start_;
  std::optional<BeliefState> belief_;
  std::optional<unik::World> world_;
  std::vector<int> start_cells_;
  std::map<int, std::vector<Action>> actions_;  // robot -> its actions in order
  bool finished_ = false;
  bool written_ = false;
  int exit_code_ = kMonitorNotRecovered;
  double wall_s_ = 0.0;
  uint32_t last_count_ = 0;
  ros::WallTime last_progress_;
  std::optional<ros::WallTime> first_measurement_;  // when the team's belief first held one
  ros::Subscriber belief_sub_;
  ros::Subscriber truth_sub_;
  std::vector<ros::Subscriber> mission_subs_;
  std::map<int, unik_search::MissionState::ConstPtr> missions_;  // robot -> latest executive state
  std::vector<ros::Subscriber> robot_belief_subs_;
  // The first robot's declaration: who, after how many of its integrated
  // measurements, and the support it reported then.
  struct Declaration {
    int robot = -1;
    uint32_t measurements = 0;
    std::vector<int> support;
  };
  std::optional<Declaration> declaration_;
  bool declarationCorrect() const;  // the declared support is the true target set
  ros::WallTimer progress_timer_;
  ros::WallTimer timeout_timer_;
  ros::WallTimer stall_timer_;
  ros::WallTimer interrupt_timer_;
};

}  // namespace unik::node
