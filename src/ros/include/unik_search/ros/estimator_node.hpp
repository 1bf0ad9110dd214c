#pragma once
// estimator_node: one robot's belief. Integrates its own and its teammates'
// measurements, each (robot, boot epoch, sequence) once; rejects malformed
// ones with counted, rate-limited warnings naming the reason; publishes the
// belief, a heat map and the integration stream that planner replicas follow.
// With estimator/durable_log/path it appends every integrated measurement to
// a durable log first and, started again (respawn), reloads it: the belief
// continues as if the node had never stopped. The log itself is the LCM
// layer's (lcm/ros/durable_log_journal.hpp), handed in by the executable as a
// JournalOpener: this library links no LCM.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>
#include <unik_search/GetIntegrated.h>
#include <unik_search/Measurement.h>

#include "unik_search/core/belief_tracker.hpp"
#include "unik_search/core/measurement_journal.hpp"
#include "unik_search/ros/node_util.hpp"
#include "unik_search/ros/params.hpp"

namespace unik::node {

// Opens the durable log of `params` (estimator/durable_log/*), handing back
// what it already holds, in log order, and its warnings; throws
// std::runtime_error (or ParamError) naming what is wrong.
using JournalOpener = std::function<std::unique_ptr<unik::MeasurementJournal>(
    const EstimatorParams& params, std::vector<unik::MeasurementRecord>* existing,
    std::vector<std::string>* warnings)>;

class EstimatorNode {
 public:
  // Reads its parameters from private_nh (throws ParamError); topics are
  // relative to the node's namespace. Without an opener a durable log
  // parameter is refused (ParamError naming it).
  explicit EstimatorNode(ros::NodeHandle& private_nh, JournalOpener open_journal = {});
  // Writes estimator/final_belief when set.
  ~EstimatorNode();

  const BeliefTracker& tracker() const { return tracker_; }
  const EstimatorParams& params() const { return params_; }

 private:
  void onMeasurement(const unik_search::Measurement::ConstPtr& msg, const char* source);
  bool onIntegratedLog(unik_search::GetIntegrated::Request& request,
                       unik_search::GetIntegrated::Response& response);
  void publishBelief();
  // Reloads the durable log (throws ParamError naming the parameter).
  void openJournal();
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& status);

  ros::NodeHandle nh_;
  ros::NodeHandle private_nh_;
  EstimatorParams params_;
  BeliefTracker tracker_;
  uint64_t epoch_;  // identifies this run to replicas
  RateLimiter limiter_;
  std::vector<unik_search::Measurement> integrated_log_;  // in integration order
  JournalOpener open_journal_;
  std::unique_ptr<unik::MeasurementJournal> journal_;  // null: no durable log
  uint64_t reloaded_ = 0;                        // measurements taken from the durable log at start
  bool declaration_logged_ = false;              // the declaration was logged (once)
  ros::Publisher belief_pub_;
  ros::Publisher heatmap_pub_;
  ros::Publisher integrated_pub_;
  ros::Subscriber own_sub_;
  ros::Subscriber team_sub_;
  ros::Subscriber operator_sub_;
  ros::ServiceServer integrated_log_service_;
  diagnostic_updater::Updater diagnostics_;
  ros::WallTimer diagnostics_timer_;
  PublisherWatch watch_;
};

}  // namespace unik::node
