#pragma once
// estimator_node: one robot's belief. Integrates its own and its teammates'
// measurements, each (robot, boot epoch, sequence) once; rejects malformed
// ones with counted, rate-limited warnings naming the reason; publishes the
// belief, a heat map and the integration stream that planner replicas follow.
#include <cstdint>
#include <string>
#include <vector>

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>
#include <unik_search/GetIntegrated.h>
#include <unik_search/Measurement.h>

#include "unik_search/ros/belief_tracker.hpp"
#include "unik_search/ros/node_util.hpp"
#include "unik_search/ros/params.hpp"

namespace unik_ros {

class EstimatorNode {
 public:
  // Reads its parameters from private_nh (throws ParamError); topics are
  // relative to the node's namespace.
  explicit EstimatorNode(ros::NodeHandle& private_nh);

  const BeliefTracker& tracker() const { return tracker_; }
  const EstimatorParams& params() const { return params_; }

 private:
  void onMeasurement(const unik_search::Measurement::ConstPtr& msg, const char* source);
  bool onIntegratedLog(unik_search::GetIntegrated::Request& request,
                       unik_search::GetIntegrated::Response& response);
  void publishBelief();
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& status);

  ros::NodeHandle nh_;
  ros::NodeHandle private_nh_;
  EstimatorParams params_;
  BeliefTracker tracker_;
  uint64_t epoch_;  // identifies this run to replicas
  RateLimiter limiter_;
  std::vector<unik_search::Measurement> log_;  // integrated, in order
  ros::Publisher belief_pub_;
  ros::Publisher heatmap_pub_;
  ros::Publisher integrated_pub_;
  ros::Subscriber own_sub_;
  ros::Subscriber team_sub_;
  ros::ServiceServer log_service_;
  diagnostic_updater::Updater diagnostics_;
  ros::WallTimer diagnostics_timer_;
  PublisherWatch watch_;
};

}  // namespace unik_ros
