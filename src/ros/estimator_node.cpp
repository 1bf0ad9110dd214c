#include "unik_search/ros/estimator_node.hpp"

#include <nav_msgs/OccupancyGrid.h>
#include <unik_search/Belief.h>
#include <unik_search/IntegratedMeasurement.h>

#include "unik_search/core/calibrated_occupancy.hpp"
#include "unik_search/ros/conversions.hpp"

namespace unik::node {

namespace {

constexpr int kConflictKey = 1000;  // rate-limiter keys: conflicting duplicates,
constexpr int kJournalKey = 1001;   // durable log write failures

}  // namespace

EstimatorNode::EstimatorNode(ros::NodeHandle& private_nh, JournalOpener open_journal)
    : private_nh_(private_nh),
      params_(loadNodeParams(private_nh, loadEstimatorParams, estimatorGroups())),
      tracker_(params_.robot_id, params_.team_size, params_.grid, params_.sensor.fov,
               params_.inference),
      epoch_(static_cast<uint64_t>(ros::WallTime::now().toNSec())),
      limiter_(params_.warn_period_s),
      open_journal_(std::move(open_journal)),
      diagnostics_(nh_, private_nh_),
      watch_(nh_, params_.no_publisher_warning_s) {
  // Before the durable log is restored: a respawned estimator declares at
  // the same measurement as before (the rule is deterministic from them).
  tracker_.applyDeclarationRule(params_.declaration);
  if (!params_.durable_log.empty()) openJournal();
  belief_pub_ = advertise<unik_search::Belief>(nh_, params_.belief);
  if (params_.publish_heatmap) heatmap_pub_ = advertise<nav_msgs::OccupancyGrid>(nh_, params_.heatmap);
  integrated_pub_ = advertise<unik_search::IntegratedMeasurement>(nh_, params_.integrated);
  integrated_log_service_ =
      nh_.advertiseService(params_.integrated_log_service, &EstimatorNode::onIntegratedLog, this);
  own_sub_ = nh_.subscribe<unik_search::Measurement>(
      params_.measurements.topic, static_cast<uint32_t>(params_.measurements.queue_size),
      [this](const unik_search::Measurement::ConstPtr& msg) { onMeasurement(msg, "own"); },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  team_sub_ = nh_.subscribe<unik_search::Measurement>(
      params_.team_measurements.topic, static_cast<uint32_t>(params_.team_measurements.queue_size),
      [this](const unik_search::Measurement::ConstPtr& msg) { onMeasurement(msg, "team"); },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  operator_sub_ = nh_.subscribe<unik_search::Measurement>(
      params_.operator_observations.topic, static_cast<uint32_t>(params_.operator_observations.queue_size),
      [this](const unik_search::Measurement::ConstPtr& msg) { onMeasurement(msg, "operator"); },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  if (params_.robot_id >= 0) watch_.watch(own_sub_, "this robot's sensing (world_node or a detector)");
  if (params_.team_size > 1 || params_.robot_id < 0) {
    watch_.watch(team_sub_, "teammates' measurements (lcm_bridge_node or a relay)");
  }
  diagnostics_.setHardwareID(params_.robot_id >= 0 ? "robot_" + std::to_string(params_.robot_id)
                                                   : "observer");
  diagnostics_.add("measurement intake", this, &EstimatorNode::diagnose);
  diagnostics_timer_ = nh_.createWallTimer(ros::WallDuration(1.0),
                                           [this](const ros::WallTimerEvent&) { diagnostics_.update(); });
  publishBelief();
  ROS_INFO("estimator for %s: %s on %dx%d cells, team of %d",
           params_.robot_id >= 0 ? ("robot " + std::to_string(params_.robot_id)).c_str() : "the observer",
           unik::toString(params_.inference.method), params_.grid.width, params_.grid.height,
           params_.team_size);
}

EstimatorNode::~EstimatorNode() {
  if (params_.final_belief_csv.empty()) return;
  if (unik::writeBeliefCsv(params_.final_belief_csv, tracker_.estimator())) {
    ROS_INFO("wrote the final belief (%u measurements) to %s", tracker_.integrated(),
             params_.final_belief_csv.c_str());
  } else {
    ROS_ERROR("cannot write the final belief to %s (estimator/final_belief)", params_.final_belief_csv.c_str());
  }
}

void EstimatorNode::openJournal() {
  std::vector<unik::MeasurementRecord> existing;
  std::vector<std::string> warnings;
  if (!open_journal_) {
    throw ParamError("parameter " + private_nh_.resolveName("estimator/durable_log") +
                     " is set, but this program was built without a durable log (run estimator_node)");
  }
  try {
    journal_ = open_journal_(params_, &existing, &warnings);
  } catch (const ParamError&) {
    throw;
  } catch (const std::exception& e) {
    throw ParamError("parameter " + private_nh_.resolveName("estimator/durable_log") + ": " + e.what());
  }
  for (const std::string& w : warnings) ROS_WARN("durable log: %s", w.c_str());
  // The log holds what this estimator integrated, in order: integrating it
  // again rebuilds the same belief, and the integration history (the
  // integrated_log service) that planner replicas rebuild from.
  for (const unik::MeasurementRecord& m : existing) {
    unik_search::Measurement msg;
    if (!toMessage(m, params_.grid, &msg)) continue;
    const Admission admission = tracker_.offer(m.measurement, msg.boot_epoch);
    if (admission.verdict != Verdict::kAccepted) {
      ROS_WARN("durable log %s: robot %d sequence %lu not reloaded: %s %s", journal_->path().c_str(),
               m.measurement.agent_id, static_cast<unsigned long>(m.measurement.sequence),
               toString(admission.verdict), admission.validation.detail.c_str());
      continue;
    }
    integrated_log_.push_back(msg);
    ++reloaded_;
  }
  ROS_INFO("durable log %s: %lu measurements reloaded%s", journal_->path().c_str(),
           static_cast<unsigned long>(reloaded_), journal_->signedLog() ? " (signed: own ones with this robot's key, teammates' as their robots signed them)" : "");
}

void EstimatorNode::onMeasurement(const unik_search::Measurement::ConstPtr& msg, const char* source) {
  unik::Measurement m;
  fromMessage(*msg, &m);
  const Admission admission = tracker_.offer(m, msg->boot_epoch);
  const double now = ros::WallTime::now().toSec();
  uint64_t suppressed = 0;
  switch (admission.verdict) {
    case Verdict::kAccepted: {
      // Durable before anyone hears of it: a crash after this line loses nothing.
      std::string error;
      if (journal_ && !journal_->append(toRecord(*msg), &error) && limiter_.allow(kJournalKey, now, &suppressed)) {
        ROS_ERROR("durable log: %s (the belief keeps the measurement) [%lu suppressed, %lu failures]",
                  error.c_str(), static_cast<unsigned long>(suppressed),
                  static_cast<unsigned long>(journal_->failures()));
      }
      integrated_log_.push_back(*msg);
      unik_search::IntegratedMeasurement out;
      out.estimator_epoch = epoch_;
      out.index = tracker_.integrated() - 1;
      out.measurement = *msg;
      integrated_pub_.publish(out);
      publishBelief();
      break;
    }
    case Verdict::kDuplicate:
      break;  // echoes and resends are expected; counted in diagnostics
    case Verdict::kConflict:
      if (limiter_.allow(kConflictKey, now, &suppressed)) {
        ROS_WARN("robot %d sequence %lu (boot epoch %lu) arrived again on %s with different "
                 "content; kept the first (did the robot restart without a new boot epoch?) "
                 "[%lu suppressed, %lu in total]",
                 msg->robot_id, static_cast<unsigned long>(msg->sequence),
                 static_cast<unsigned long>(msg->boot_epoch), source,
                 static_cast<unsigned long>(suppressed),
                 static_cast<unsigned long>(tracker_.ledger().conflicts()));
      }
      break;
    case Verdict::kRejected: {
      const unik::MeasurementError reason = admission.validation.error;
      if (limiter_.allow(static_cast<int>(reason), now, &suppressed)) {
        ROS_WARN("rejected a measurement on %s (robot %d, sequence %lu): %s: %s "
                 "[%lu suppressed, %lu %s in total]",
                 source, msg->robot_id, static_cast<unsigned long>(msg->sequence),
                 unik::toString(reason), admission.validation.detail.c_str(),
                 static_cast<unsigned long>(suppressed),
                 static_cast<unsigned long>(tracker_.ledger().rejected(reason)), unik::toString(reason));
      }
      break;
    }
  }
}

bool EstimatorNode::onIntegratedLog(unik_search::GetIntegrated::Request& request,
                                    unik_search::GetIntegrated::Response& response) {
  response.estimator_epoch = epoch_;
  response.total = static_cast<uint32_t>(integrated_log_.size());
  response.first_index = std::min<uint32_t>(request.from_index, response.total);
  uint32_t end = response.total;
  if (request.max_count > 0) end = std::min<uint32_t>(end, response.first_index + request.max_count);
  response.measurements.assign(integrated_log_.begin() + response.first_index, integrated_log_.begin() + end);
  return true;
}

void EstimatorNode::publishBelief() {
  const BeliefState state = tracker_.state();
  if (state.declared && !declaration_logged_) {
    declaration_logged_ = true;
    ROS_INFO("declared the search complete after %u integrated measurements: P(done) %.4f >= 1 - %g, %zu targets "
             "reported", state.measurements_at_declaration, state.probability_done, params_.declaration.delta,
             state.support.size());
  }
  unik_search::Belief belief;
  toMessage(state, &belief);
  belief.header.stamp = ros::Time::now();
  belief.header.frame_id = params_.frame_id;
  belief_pub_.publish(belief);
  if (params_.publish_heatmap && heatmap_pub_.getNumSubscribers() > 0) {
    nav_msgs::OccupancyGrid grid;
    toOccupancyGrid(state, &grid);
    grid.header = belief.header;
    grid.info.map_load_time = belief.header.stamp;
    heatmap_pub_.publish(grid);
  }
}

void EstimatorNode::diagnose(diagnostic_updater::DiagnosticStatusWrapper& status) {
  const MeasurementLedger& ledger = tracker_.ledger();
  if (ledger.rejected() > 0 || ledger.conflicts() > 0) {
    status.summary(diagnostic_msgs::DiagnosticStatus::WARN, "some measurements were rejected");
  } else {
    status.summary(diagnostic_msgs::DiagnosticStatus::OK, "all measurements valid");
  }
  status.add("integrated", ledger.accepted());
  status.add("duplicates", ledger.duplicates());
  status.add("conflicts", ledger.conflicts());
  status.add("rejected", ledger.rejected());
  for (int e = 1; e < unik::kMeasurementErrorCount; ++e) {
    const auto reason = static_cast<unik::MeasurementError>(e);
    status.add(std::string("rejected ") + unik::toString(reason), ledger.rejected(reason));
  }
  status.add("method", std::string(unik::toString(params_.inference.method)));
  // How often measurements arrived out of canonical order (each costs a redo).
  status.add("reintegrated", tracker_.estimator().measurementsReintegrated());
  // The stopping rule (docs/declaration.md) and, for the calibrated method,
  // what it has learnt of each robot's sensor.
  status.add("P(done)", tracker_.estimator().probabilityDone());
  status.add("declared", tracker_.declared());
  status.add("declared at", tracker_.measurementsAtDeclaration());
  if (const unik::SensorCalibrationState* calibration = unik::sensorCalibrationOf(tracker_.estimator())) {
    status.add("calibration re-estimations", calibration->re_estimations);
    status.add("calibration measurements used", calibration->measurements_used);
    for (const unik::AgentSensorEstimate& a : calibration->agents) {
      const std::string robot = "robot " + std::to_string(a.agent_id);
      status.add(robot + " sigma^2 coefficient", a.coefficient);
      status.add(robot + " clutter share", a.false_alarm);
    }
  }
  if (journal_) {
    if (journal_->failures() > 0) {
      status.mergeSummary(diagnostic_msgs::DiagnosticStatus::WARN, "durable log writes failed");
    }
    status.add("durable log", journal_->path());
    status.add("durable log reloaded", reloaded_);
    status.add("durable log appended", journal_->appended());
    status.add("durable log failures", journal_->failures());
  }
}

}  // namespace unik::node
