#pragma once
// team_view_node (ground station): draws the team in RViz from what the
// observer bridge and estimator publish. The team belief as a heat map on
// RViz's full costmap colour ramp; per robot its pose (from heartbeats, else
// where its last measurement was taken), path, last field of view and a
// label with its mission state, greyed with the time since when not heard
// for peer_stale_after; likely targets labelled with their probability.
// Geometry lives in unik_core (team_view.hpp); this node converts and wires.
#include <optional>
#include <string>
#include <vector>

#include <ros/ros.h>
#include <std_msgs/Header.h>
#include <unik_search/Belief.h>
#include <unik_search/IntegratedMeasurement.h>
#include <unik_search/TeamStatus.h>
#include <visualization_msgs/MarkerArray.h>

#include "unik_search/core/action.hpp"
#include "unik_search/core/team_view.hpp"
#include "unik_search/core/measurement_ledger.hpp"
#include "unik_search/ros/node_util.hpp"
#include "unik_search/ros/params.hpp"

namespace unik::node {

struct TeamViewParams {
  int team_size = 1;
  unik::GridGeometry grid;
  unik::FovParams fov;              // sensor/*: the fields of view drawn
  std::string frame_id = "map";     // view/frame_id
  int max_path = 30;                // view/max_path: actions drawn per robot (its latest)
  int max_targets = 10;             // view/max_targets: likely targets labelled
  double period_s = 1.0;            // [s] view/period: markers republished (the "not heard" ages)
  // [s] view/stale_after: with no team_status (no bridge, as in scripts/demo
  // --rviz), a robot whose last integrated measurement is older is stale.
  double stale_without_status_s = 30.0;
  double no_publisher_warning_s = 5.0;  // [s]
  TopicParams belief{topics::kBelief, 2, false};
  TopicParams integrated{topics::kIntegratedMeasurements, 1000, false};
  TopicParams team_status{topics::kTeamStatus, 2, false};
  TopicParams markers{topics::kTeamMarkers, 2, true};
  TopicParams heatmap{topics::kTeamHeatmap, 2, true};
};
// team_size, grid/*, sensor/*, view/*, subscribers/{belief,integrated_measurements,team_status}/*,
// publishers/{team_markers,team_heatmap}/*.
TeamViewParams loadTeamViewParams(ParamReader& reader);
// The groups of its own parameters (unread ones are warned about).
const std::vector<std::string>& teamViewGroups();

// One robot as the ground station draws it.
struct RobotView {
  int robot_id = 0;
  bool heard = false;          // a heartbeat or request arrived
  bool stale = true;           // not heard for peer_stale_after (or never)
  double heard_ago_s = 0.0;    // [s] (heard)
  std::string state = "unknown";  // its mission state (heartbeat v3), else "unknown"
  std::optional<unik::PlanarPose> pose;
  unik::RobotTrack track;
  std::vector<int> fov;        // cells of its last action's field of view
};

// With no team_status, what the integrated measurements say of a robot:
// heard once one arrived (last_measurement_s finite), stale when the last is
// older than stale_after_s [s]; its mission state stays unknown.
void markHeardByMeasurements(double last_measurement_s, double now_s, double stale_after_s, RobotView* robot);

// The whole marker set, starting with a DELETEALL so that markers of
// targets no longer likely disappear. Namespaces: grid, robots, paths, fov,
// labels, label_leaders, targets, target_labels.
visualization_msgs::MarkerArray teamMarkers(const unik::GridGeometry& grid, const std_msgs::Header& header,
                                            const std::vector<RobotView>& robots,
                                            const std::vector<unik::LikelyTarget>& targets,
                                            const std::string& method);

class TeamViewNode {
 public:
  explicit TeamViewNode(ros::NodeHandle& private_nh);

 private:
  void onBelief(const unik_search::Belief::ConstPtr& msg);
  void onIntegrated(const unik_search::IntegratedMeasurement::ConstPtr& msg);
  void onStatus(const unik_search::TeamStatus::ConstPtr& msg);
  void publishMarkers();

  ros::NodeHandle nh_;
  TeamViewParams params_;
  unik::ActionSet actions_;
  unik::TeamTracks tracks_;
  RateLimiter limiter_;
  std::optional<unik_search::TeamStatus> status_;
  std::vector<double> last_measurement_s_;  // [s] wall time, per robot; NaN: none yet
  std::vector<unik::LikelyTarget> targets_;
  std::string method_;
  ros::Publisher markers_pub_, heatmap_pub_;
  ros::Subscriber belief_sub_, integrated_sub_, status_sub_;
  ros::WallTimer timer_;
  PublisherWatch watch_;
};

}  // namespace unik::node
