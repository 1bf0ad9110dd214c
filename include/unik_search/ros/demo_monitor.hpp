#pragma once
// demo_monitor_node: watches a simulated team for scripts/demo. Prints
// progress, stops when the team's belief recovers every target or the budget
// is spent, and writes DIR/summary.json and DIR/final_state.json (the final
// belief, robot paths, FOVs and true targets, for scripts/plot_belief.py).
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <ros/ros.h>
#include <unik_search/Belief.h>
#include <unik_search/GroundTruth.h>
#include <unik_search/Measurement.h>

#include "unik_search/core/world.hpp"
#include "unik_search/ros/conversions.hpp"
#include "unik_search/ros/params.hpp"

namespace unik_ros {

struct MonitorParams {
  int agents = 1;
  int targets = 0;
  int seed = 0;
  int max_measurements = 800;
  std::string out_dir;                            // required
  std::string belief_topic = "/team/belief";      // the team's (observer's) belief
  std::string ground_truth_topic = "/ground_truth";
  std::string team_topic = "/team_measurements";  // every robot's measurements
  double progress_period_s = 2.0;                 // [s] wall time between progress lines
  double timeout_s = 0.0;                         // [s] wall; 0: none
  double stall_timeout_s = 60.0;                  // [s] wall without a new measurement; 0: none
};
// agents, targets, seed, max_measurements, out_dir, belief_topic,
// ground_truth_topic, team_topic, progress_period, timeout, stall_timeout.
MonitorParams loadMonitorParams(ParamReader& reader);

// Exit status of the monitor: 0 recovered, 1 not recovered, 3 output not written.
constexpr int kMonitorRecovered = 0;
constexpr int kMonitorNotRecovered = 1;
constexpr int kMonitorOutputFailed = 3;

class DemoMonitor {
 public:
  explicit DemoMonitor(ros::NodeHandle& private_nh);
  // After ros::spin() returns: writes the outputs of an interrupted run.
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
  void onGroundTruth(const unik_search::GroundTruth::ConstPtr& msg);
  void onMeasurement(const unik_search::Measurement::ConstPtr& msg);
  void evaluate();
  void checkStall();
  void printProgress(bool final_line);
  // Ends the run: waits (at most 1 s) until the team topic delivered every
  // measurement of the belief, for complete paths, then writes the outputs.
  void finish(bool recovered, const std::string& why);
  void complete();
  size_t actionsRecorded() const;
  bool writeOutputs(bool recovered) const;

  MonitorParams params_;
  ros::NodeHandle nh_;
  ros::WallTime start_;
  std::optional<BeliefState> belief_;
  std::optional<unik::World> world_;
  std::vector<int> start_cells_;
  std::map<int, std::map<uint64_t, Action>> actions_;  // robot -> sequence -> action
  bool finished_ = false;
  bool recovered_ = false;
  bool written_ = false;
  ros::WallTime finish_requested_;
  ros::WallTimer drain_timer_;
  int exit_code_ = kMonitorNotRecovered;
  double wall_s_ = 0.0;
  uint32_t last_count_ = 0;
  std::optional<ros::WallTime> first_measurement_;  // when the team's belief first held one
  ros::WallTime last_progress_;
  ros::Subscriber belief_sub_;
  ros::Subscriber truth_sub_;
  ros::Subscriber team_sub_;
  ros::WallTimer progress_timer_;
  ros::WallTimer timeout_timer_;
  ros::WallTimer stall_timer_;
};

}  // namespace unik_ros
