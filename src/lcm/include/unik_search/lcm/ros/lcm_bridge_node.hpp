#pragma once
// lcm_bridge_node: shares a robot's measurements with its teammates over LCM
// UDP multicast and hands theirs to its estimator (paper Sec. II: share when
// possible, never wait).
//
//  measurements (own) ──> TeamLink ──> LCM team channel (signed)
//  LCM ──> checks, MAC, decode, validate, dedupe ──> team_measurements
//
// Threads: LCM runs on a thread of its own (LcmTransport: receive, publish,
// heartbeats, requests and re-offers within the bandwidth budget); the
// hand-off to the estimator and the bookkeeping of what it holds (its
// integrated_measurements stream and integrated_log service) run on a second
// ROS callback queue with its own spinner; the node's main queue only takes
// own measurements and publishes diagnostics. No callback waits for the
// network; every queue is bounded.
//
// Own measurements keep the identity the estimator integrated them under
// (robot, boot_epoch, sequence, as the sensing node stamped them): the bridge
// never renumbers, so a restarted bridge or estimator changes nothing
// teammates see. The bridge's own boot epoch (its start time) only numbers
// its heartbeats and requests. Own measurements the bridge missed (it
// started late, a message was lost) are taken from the estimator's stream.
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <unik_search/Belief.h>
#include <unik_search/IntegratedMeasurement.h>
#include <unik_search/Measurement.h>
#include <unik_search/TeamStatus.h>
#include <unik_search/MissionState.h>
#include <unik_search/OperatorCommand.h>
#include <unik_search/RobotState.h>

#include "unik_search/lcm/lcm_transport.hpp"
#include "unik_search/lcm/ros/bridge_params.hpp"
#include "unik_search/lcm/ros/delivery_tracker.hpp"
#include "unik_search/lcm/team_link.hpp"
#include "unik_search/core/measurement_ledger.hpp"
#include "unik_search/ros/node_util.hpp"

namespace unik::node {

class LcmBridgeNode {
 public:
  // Reads and validates its parameters (throws ParamError naming the bad
  // one, including an LCM URL on which LCM cannot start) and starts sharing.
  explicit LcmBridgeNode(ros::NodeHandle& private_nh);
  // Stops both threads; writes bridge/stats_file when set.
  ~LcmBridgeNode();

  const BridgeParams& params() const { return params_; }

 private:
  // Main queue.
  void diagnoseLink(diagnostic_updater::DiagnosticStatusWrapper& status);
  void diagnosePeer(int robot, diagnostic_updater::DiagnosticStatusWrapper& status);
  // Delivery queue.
  void handOff();
  // Accepted operator commands to ROS (delivery queue).
  void handOffOperator();
  void onIntegrated(const unik_search::IntegratedMeasurement::ConstPtr& msg);
  void redeliver();
  // Fetches the estimator's integrated measurements from next_index_ (up_to
  // 0: all) through its service; false when it did not answer.
  bool catchUp(uint32_t up_to);
  // One measurement the estimator integrated, at stream index `index`.
  void noteIntegrated(const unik_search::Measurement& msg);
  // Both queues: offers an own measurement to the team once; `source` names
  // where it came from in warnings.
  void shareOwn(const unik_search::Measurement& msg, const char* source, bool from_stream);
  void restoreFromDurableLog();
  // Re-reads roster_file when it changed and hands a newer version's
  // operators to the link (logged; a refused update is logged too).
  void adoptRosterUpdate();
  std::string statsJson() const;
  // Every teammate as the link knows it now (team_status).
  unik_search::TeamStatus teamStatus() const;
  // Main queue: what the next heartbeats say of this robot.
  void onRobotState(const unik_search::RobotState::ConstPtr& msg);
  void onMissionState(const unik_search::MissionState::ConstPtr& msg);
  void onBelief(const unik_search::Belief::ConstPtr& msg);
  void publishStatus();

  ros::NodeHandle nh_;
  ros::NodeHandle private_nh_;
  BridgeParams params_;
  const int64_t boot_epoch_;  // [us since 1970]
  const std::string url_;
  unik::team::Authenticator auth_;
  unik::team::TeamLink link_;
  std::unique_ptr<unik::team::LcmTransport> transport_;
  RateLimiter limiter_;  // main and delivery queue: guarded by own_mutex_

  // Own measurements shared so far (validation, duplicates, conflicts).
  std::mutex own_mutex_;
  MeasurementLedger own_ledger_;
  std::atomic<uint64_t> own_from_stream_{0};  // own measurements learnt from the estimator's stream
  std::atomic<uint64_t> own_refused_{0};      // own measurements the team link refused

  // Delivery queue state.
  ros::CallbackQueue delivery_queue_;
  ros::NodeHandle delivery_nh_;
  DeliveryTracker delivery_;
  bool have_estimator_epoch_ = false;
  uint64_t estimator_epoch_ = 0;
  uint32_t next_index_ = 0;  // estimator stream index expected next
  std::atomic<uint64_t> handed_over_{0};
  std::atomic<uint64_t> pending_{0};
  std::atomic<uint64_t> handed_again_{0};
  std::atomic<uint64_t> estimator_restarts_{0};
  ros::Publisher team_pub_;
  ros::Publisher operator_pub_, observation_pub_;
  ros::Subscriber integrated_sub_;
  ros::ServiceClient log_client_;
  ros::WallTimer handoff_timer_;
  ros::WallTimer redeliver_timer_;
  std::unique_ptr<ros::AsyncSpinner> delivery_spinner_;

  ros::Subscriber own_sub_;
  ros::Publisher status_pub_;
  ros::WallTimer status_timer_;
  ros::Subscriber robot_state_sub_, mission_state_sub_, belief_sub_;
  std::mutex status_mutex_;
  unik::team::RobotStatus status_;  // guarded by status_mutex_
  diagnostic_updater::Updater diagnostics_;
  ros::WallTimer diagnostics_timer_;
  int64_t roster_changed_ns_ = 0;  // [ns since 1970] roster_file's mtime when last checked
  PublisherWatch watch_;
};

}  // namespace unik::node
