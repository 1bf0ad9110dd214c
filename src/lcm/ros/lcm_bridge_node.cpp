#include "unik_search/lcm/ros/lcm_bridge_node.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <climits>
#include <filesystem>
#include <fstream>

#include <unik_search/GetIntegrated.h>

#include "unik_search/core/action.hpp"
#include "unik_search/core/operator_observation.hpp"
#include "unik_search/lcm/boot_epoch.hpp"
#include "unik_search/lcm/durable_log.hpp"
#include "unik_search/ros/conversions.hpp"
#include "unik_search/lcm/ros/durable_log_journal.hpp"

namespace unik::node {

namespace {

int64_t bootEpoch(const BridgeParams& p) {
  std::error_code ec;
  const std::filesystem::path folder = std::filesystem::path(p.boot_counter_file).parent_path();
  if (!folder.empty()) std::filesystem::create_directories(folder, ec);
  int64_t epoch = 0;
  std::string error;
  if (!unik::team::nextBootEpoch(p.boot_counter_file, &epoch, &error)) {
    throw ParamError("parameter bridge/boot_counter_file: " + error);
  }
  return epoch;
}

int largestFov(const BridgeParams& p) { return unik::ActionSet(p.grid, p.sensor.fov).maxFovSize(); }

// Rate-limiter keys.
constexpr int kForeignKey = 1;
constexpr int kConflictKey = 2;
constexpr int kInvalidKey = 3;
constexpr int kRefusedKey = 4;

// At most this many measurements handed over again per redelivery period.
constexpr size_t kMaxHandedAgain = 1000;

void addCounts(diagnostic_updater::DiagnosticStatusWrapper& status, const std::string& prefix,
               const unik::team::Counts& counts) {
  uint64_t total = 0;
  for (const auto& [reason, n] : counts) total += n;
  status.add(prefix, total);
  for (const auto& [reason, n] : counts) status.add(prefix + " " + reason, n);
}

}  // namespace

LcmBridgeNode::LcmBridgeNode(ros::NodeHandle& private_nh)
    : private_nh_(private_nh),
      params_(loadNodeParams(private_nh, loadBridgeParams, bridgeGroups())),
      boot_epoch_(bootEpoch(params_)),
      url_(unik::team::withReceiveBuffer(params_.lcm_url, params_.receive_buffer_bytes)),
      auth_(params_.team_key, params_.mission, params_.roster,
            params_.robot_id < 0 ? std::map<int, unik::team::RobotKey>{}  // an observer signs nothing
                                 : std::map<int, unik::team::RobotKey>{{params_.robot_id, params_.robot_key}},
            params_.observer_key_file.empty() ? nullptr : &params_.observer_key),
      link_(teamLinkParams(params_, boot_epoch_), auth_),
      limiter_(params_.warn_period_s),
      own_ledger_(params_.grid, params_.team_size, largestFov(params_)),
      delivery_(static_cast<size_t>(params_.pending_capacity)),
      diagnostics_(nh_, private_nh_),
      watch_(nh_, params_.no_publisher_warning_s) {
  restoreFromDurableLog();
  std::string error;
  transport_ = unik::team::LcmTransport::create(url_, &link_, &error);
  if (!transport_) throw ParamError("parameter " + private_nh_.resolveName("lcm_url") + ": " + error);

  // The hand-off to the estimator and its bookkeeping: a queue of their own.
  delivery_nh_ = nh_;
  delivery_nh_.setCallbackQueue(&delivery_queue_);
  team_pub_ = advertise<unik_search::Measurement>(delivery_nh_, params_.team_measurements);
  operator_pub_ = advertise<unik_search::OperatorCommand>(delivery_nh_, params_.operator_commands);
  observation_pub_ = advertise<unik_search::Measurement>(delivery_nh_, params_.operator_observations);
  log_client_ = delivery_nh_.serviceClient<unik_search::GetIntegrated>(params_.integrated_log_service);
  integrated_sub_ = delivery_nh_.subscribe(params_.integrated.topic,
                                           static_cast<uint32_t>(params_.integrated.queue_size),
                                           &LcmBridgeNode::onIntegrated, this, ros::TransportHints().tcpNoDelay());
  handoff_timer_ = delivery_nh_.createWallTimer(ros::WallDuration(params_.handoff_period_s),
                                                [this](const ros::WallTimerEvent&) { handOff(); });
  redeliver_timer_ = delivery_nh_.createWallTimer(ros::WallDuration(params_.redeliver_period_s),
                                                  [this](const ros::WallTimerEvent&) { redeliver(); });

  const bool observer = params_.robot_id < 0;
  if (!observer) {  // an observer takes no measurements of its own and has no state to report
    own_sub_ = nh_.subscribe<unik_search::Measurement>(
        params_.measurements.topic, static_cast<uint32_t>(params_.measurements.queue_size),
        [this](const unik_search::Measurement::ConstPtr& msg) { shareOwn(*msg, "measurements", false); },
        ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
    robot_state_sub_ = nh_.subscribe(params_.robot_state.topic, static_cast<uint32_t>(params_.robot_state.queue_size),
                                     &LcmBridgeNode::onRobotState, this);
    mission_state_sub_ = nh_.subscribe(params_.mission_state.topic,
                                       static_cast<uint32_t>(params_.mission_state.queue_size),
                                       &LcmBridgeNode::onMissionState, this);
    belief_sub_ = nh_.subscribe(params_.belief.topic, static_cast<uint32_t>(params_.belief.queue_size),
                                &LcmBridgeNode::onBelief, this);
    watch_.watch(own_sub_, "this robot's sensing (world_node or a detector)");
  }
  watch_.watch(integrated_sub_, observer ? "the team's (observer) estimator_node" : "this robot's estimator_node");

  status_pub_ = advertise<unik_search::TeamStatus>(nh_, params_.team_status);
  status_timer_ = nh_.createWallTimer(ros::WallDuration(1.0),
                                      [this](const ros::WallTimerEvent&) { status_pub_.publish(teamStatus()); });

  diagnostics_.setHardwareID(observer ? std::string("observer") : "robot_" + std::to_string(params_.robot_id));
  diagnostics_.add("lcm bridge", this, &LcmBridgeNode::diagnoseLink);
  for (int j = 0; j < params_.team_size; ++j) {
    if (j == params_.robot_id) continue;
    diagnostics_.add("lcm peer robot_" + std::to_string(j),
                     [this, j](diagnostic_updater::DiagnosticStatusWrapper& s) { diagnosePeer(j, s); });
  }
  diagnostics_timer_ = nh_.createWallTimer(ros::WallDuration(1.0), [this](const ros::WallTimerEvent&) {
    adoptRosterUpdate();
    diagnostics_.update();
  });

  transport_->start(params_.tick_period_s);
  delivery_spinner_ = std::make_unique<ros::AsyncSpinner>(1, &delivery_queue_);
  delivery_spinner_->start();
  if (observer) ROS_INFO("observer bridge (robot_id -1): receives the whole team, sends nothing");
  if (observer && params_.observer_key_file.empty()) {
    ROS_INFO("no observer_key_file: every team packet is checked by its Ed25519 signature (give the ground station "
             "a key listed in the roster, unik_keygen observer, to check receiver MACs instead)");
  } else if (observer) {
    ROS_INFO("observer %d of the roster (key %s): checks its receiver MAC in each team packet (the signature where "
             "a packet has none for it)", -params_.observer_id, params_.observer_key_file.c_str());
  }
  ROS_INFO("lcm bridge for robot %d of %d on %s (LCM %s), mission %s, boot epoch %ld, budget %.0f bytes/s",
           params_.robot_id, params_.team_size, url_.c_str(), unik::team::lcmVersionInfo().c_str(),
           params_.mission.idHex().c_str(),
           static_cast<long>(boot_epoch_), params_.budget_bytes_per_s);
}

void LcmBridgeNode::adoptRosterUpdate() {
  // A roster update is a new roster file of the mission with a higher
  // version put in place of roster_file (its operators: an operator added
  // or revoked mid-mission); checked at most once per change of the file.
  struct stat st {};
  if (::stat(params_.roster_file.c_str(), &st) != 0) return;
  const int64_t changed = static_cast<int64_t>(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec;
  if (roster_changed_ns_ == 0) roster_changed_ns_ = changed;  // the roster the bridge started with
  if (changed == roster_changed_ns_) return;
  roster_changed_ns_ = changed;
  unik::team::Roster update;
  std::string error;
  if (!unik::team::Roster::load(params_.roster_file, params_.team_key, params_.mission, &update, &error)) {
    ROS_ERROR("roster update refused: %s", error.c_str());
    return;
  }
  if (!link_.adoptRoster(update, &error)) {
    ROS_ERROR("roster update %s refused: %s", params_.roster_file.c_str(), error.c_str());
    return;
  }
  std::string operators;
  for (const auto& [n, key] : update.operators) operators += (operators.empty() ? "" : ", ") + std::to_string(n);
  ROS_WARN("adopted roster version %ld of %s: operators now {%s}", static_cast<long>(update.version),
           params_.roster_file.c_str(), operators.c_str());
}

LcmBridgeNode::~LcmBridgeNode() {
  if (delivery_spinner_) delivery_spinner_->stop();
  handoff_timer_.stop();
  redeliver_timer_.stop();
  if (transport_) transport_->stop();
  if (params_.stats_file.empty()) return;
  std::ofstream out(params_.stats_file);
  out << statsJson();
  if (!out) ROS_ERROR("cannot write the bridge's counts to %s (bridge/stats_file)", params_.stats_file.c_str());
}

void LcmBridgeNode::restoreFromDurableLog() {
  if (params_.durable_log.empty()) return;
  struct stat st {};
  if (stat(params_.durable_log.c_str(), &st) != 0) {
    ROS_INFO("no durable log at %s yet: nothing to restore", params_.durable_log.c_str());
    return;
  }
  // Only what verifies under this mission's key is restored, and re-offered
  // as the very bytes that verified: the bridge never signs a log's content.
  unik::team::LogContents log;
  std::string error, mode_warning;
  if (!unik::team::checkOwnFile(params_.durable_log, true, &mode_warning, &error) ||
      !unik::team::readDurableLog(params_.durable_log, &auth_, &log, &error)) {
    ROS_WARN("not restoring from the durable log: %s", error.c_str());
    return;
  }
  if (!mode_warning.empty()) ROS_WARN("%s", mode_warning.c_str());
  for (const std::string& w : log.warnings) ROS_WARN("durable log: %s", w.c_str());
  if (log.skipped > 0 || log.damaged_bytes > 0 || log.chain_breaks > 0) {
    ROS_WARN("durable log %s: %ld events skipped, %ld bytes damaged, %ld chain breaks (see above); restoring the "
             "%zu verified measurements only", params_.durable_log.c_str(), static_cast<long>(log.skipped),
             static_cast<long>(log.damaged_bytes), static_cast<long>(log.chain_breaks), log.measurements.size());
  }
  uint64_t restored = 0, own = 0;
  for (size_t i = 0; i < log.measurements.size(); ++i) {
    const unik::team::TeamMeasurement& m = log.measurements[i];
    if (unik::isOperatorObservation(m.measurement)) continue;  // never shared
    if (!link_.restore(log.packets[i], &error)) {
      ROS_WARN("durable log %s: robot %d sequence %lu not restored: %s", params_.durable_log.c_str(),
               m.measurement.agent_id, static_cast<unsigned long>(m.measurement.sequence), error.c_str());
      continue;
    }
    ++restored;
    if (m.measurement.agent_id == params_.robot_id) {
      own_ledger_.admit(m.measurement, static_cast<uint64_t>(m.boot_epoch));
      ++own;
    }
  }
  ROS_INFO("restored %lu measurements (%lu own) from %s: teammates that lack them get them again",
           static_cast<unsigned long>(restored), static_cast<unsigned long>(own), params_.durable_log.c_str());
}

void LcmBridgeNode::onRobotState(const unik_search::RobotState::ConstPtr& msg) {
  if (msg->robot_id != params_.robot_id) return;  // a teammate's (single-master simulation)
  {
    std::lock_guard<std::mutex> lock(status_mutex_);
    status_.pose_valid = true;
    status_.x = msg->pose.position.x;
    status_.y = msg->pose.position.y;
    status_.yaw = yawOf(msg->pose);
  }
  publishStatus();
}

void LcmBridgeNode::onMissionState(const unik_search::MissionState::ConstPtr& msg) {
  if (msg->robot_id != params_.robot_id) return;
  {
    std::lock_guard<std::mutex> lock(status_mutex_);
    // heartbeat_t numbers the executive's states from 1 (0: no executive).
    status_.mission_state = msg->state <= unik_search::MissionState::DECLARED ? msg->state + 1
                                                                               : unik::team::kMissionStateUnknown;
  }
  publishStatus();
}

void LcmBridgeNode::onBelief(const unik_search::Belief::ConstPtr& msg) {
  if (msg->robot_id != params_.robot_id) return;
  {
    std::lock_guard<std::mutex> lock(status_mutex_);
    status_.probability_done = msg->probability_done;  // NaN (cannot say) goes out as -1 (toLcm)
  }
  publishStatus();
}

void LcmBridgeNode::publishStatus() {
  std::lock_guard<std::mutex> lock(status_mutex_);
  link_.setOwnStatus(status_);
}

void LcmBridgeNode::shareOwn(const unik_search::Measurement& msg, const char* source, bool from_stream) {
  const double now = ros::WallTime::now().toSec();
  uint64_t suppressed = 0;
  std::lock_guard<std::mutex> lock(own_mutex_);
  if (msg.robot_id != params_.robot_id) {
    if (limiter_.allow(kForeignKey, now, &suppressed)) {
      ROS_WARN("ignoring robot %d's measurement on %s: this bridge shares robot %d's own measurements only "
               "(teammates' arrive over LCM) [%lu suppressed]",
               msg.robot_id, source, params_.robot_id, static_cast<unsigned long>(suppressed));
    }
    return;
  }
  unik::Measurement m;
  fromMessage(msg, &m);
  // Each robot makes its own from the operator's command: never shared.
  if (unik::isOperatorObservation(m)) return;
  const Admission admission = own_ledger_.admit(m, msg.boot_epoch);
  switch (admission.verdict) {
    case Verdict::kDuplicate:
      return;  // a resend, or seen on both the topic and the estimator's stream
    case Verdict::kConflict:
      if (limiter_.allow(kConflictKey, now, &suppressed)) {
        ROS_WARN("own sequence %lu of boot epoch %lu came again on %s with other content; the first was "
                 "shared. A sensing node that restarts must stamp a new boot_epoch [%lu suppressed]",
                 static_cast<unsigned long>(msg.sequence), static_cast<unsigned long>(msg.boot_epoch), source,
                 static_cast<unsigned long>(suppressed));
      }
      return;
    case Verdict::kRejected:
      if (limiter_.allow(kInvalidKey, now, &suppressed)) {
        ROS_WARN("not sharing own measurement %lu from %s: %s: %s [%lu suppressed]",
                 static_cast<unsigned long>(msg.sequence), source, unik::toString(admission.validation.error),
                 admission.validation.detail.c_str(), static_cast<unsigned long>(suppressed));
      }
      return;
    case Verdict::kAccepted:
      break;
  }
  const unik::team::TeamMeasurement tm = toRecord(msg);
  std::string error;
  if (!link_.offerOwn(m, tm.boot_epoch, tm.sender_utime > 0 ? tm.sender_utime : unik::team::nowMicros(),
                      nullptr, &error)) {
    ++own_refused_;
    if (limiter_.allow(kRefusedKey, now, &suppressed)) {
      ROS_WARN("the team link refused own measurement %lu: %s [%lu suppressed]",
               static_cast<unsigned long>(msg.sequence), error.c_str(), static_cast<unsigned long>(suppressed));
    }
    return;
  }
  if (from_stream) ++own_from_stream_;
}

void LcmBridgeNode::handOffOperator() {
  unik::team::OperatorCommand c;
  while (link_.popOperatorCommand(&c)) {
    unik_search::OperatorCommand msg;
    msg.header.stamp.fromNSec(static_cast<uint64_t>(std::max<int64_t>(c.sender_utime, 0)) * 1000);
    msg.command = static_cast<uint8_t>(c.kind);
    msg.sender_id = c.sender_id;
    msg.sequence = c.sequence;
    msg.robot_id = c.robot_id;
    msg.confidence = c.confidence;
    msg.cells.assign(c.cells.begin(), c.cells.end());
    operator_pub_.publish(msg);
    ROS_INFO("robot %d: operator %d's command %ld: %s", params_.robot_id, c.sender_id,
             static_cast<long>(c.sequence), unik::team::describe(c).c_str());
    if (c.kind != unik::team::OperatorCommand::Kind::kConfirm && c.kind != unik::team::OperatorCommand::Kind::kReject) {
      continue;
    }
    unik_search::Measurement observation;
    if (toMessage(unik::team::operatorObservationFor(c, params_.robot_id), params_.grid, &observation)) {
      observation_pub_.publish(observation);
    }
  }
}

void LcmBridgeNode::handOff() {
  handOffOperator();
  const double now = ros::WallTime::now().toSec();
  unik::team::TeamMeasurement tm;
  while (link_.popPeerMeasurement(&tm)) {
    unik_search::Measurement msg;
    if (!toMessage(tm, params_.grid, &msg)) continue;  // validated by the link: cannot happen
    msg.signed_packet = tm.packet;  // the estimator logs it as its robot signed it
    team_pub_.publish(msg);
    ++handed_over_;
    delivery_.add(msg, now);
  }
  pending_ = delivery_.pending();
}

void LcmBridgeNode::noteIntegrated(const unik_search::Measurement& msg) {
  if (msg.robot_id == params_.robot_id) {
    shareOwn(msg, "the estimator's integrated_measurements", true);
  } else {
    delivery_.acknowledge(keyOf(msg));
  }
}

void LcmBridgeNode::onIntegrated(const unik_search::IntegratedMeasurement::ConstPtr& msg) {
  if (!have_estimator_epoch_ || msg->estimator_epoch != estimator_epoch_) {
    if (have_estimator_epoch_) {
      ++estimator_restarts_;
      ROS_WARN("the estimator restarted: checking that it holds every teammate measurement handed over");
    }
    have_estimator_epoch_ = true;
    estimator_epoch_ = msg->estimator_epoch;
    next_index_ = 0;
  }
  // Whatever the index, it is integrated (acknowledging twice is harmless).
  noteIntegrated(msg->measurement);
  if (msg->index < next_index_) return;
  if (msg->index > next_index_ && !catchUp(msg->index)) return;
  if (msg->index == next_index_) ++next_index_;
  pending_ = delivery_.pending();
}

bool LcmBridgeNode::catchUp(uint32_t up_to) {
  for (int attempt = 0; attempt < 2; ++attempt) {
    unik_search::GetIntegrated srv;
    srv.request.from_index = next_index_;
    srv.request.max_count = up_to > next_index_ ? up_to - next_index_ : 0;
    // No waitForExistence: the delivery queue never waits for the estimator.
    if (!log_client_.call(srv)) return false;
    if (!have_estimator_epoch_ || srv.response.estimator_epoch != estimator_epoch_) {
      if (have_estimator_epoch_) {
        ++estimator_restarts_;
        ROS_WARN("the estimator restarted: checking that it holds every teammate measurement handed over");
      }
      have_estimator_epoch_ = true;
      estimator_epoch_ = srv.response.estimator_epoch;
      next_index_ = 0;
      up_to = 0;
      continue;
    }
    if (srv.response.first_index != next_index_) return false;
    for (const unik_search::Measurement& m : srv.response.measurements) {
      noteIntegrated(m);
      ++next_index_;
    }
    return true;
  }
  return false;
}

void LcmBridgeNode::redeliver() {
  catchUp(0);  // what the estimator integrated meanwhile (and whether it restarted)
  const double now = ros::WallTime::now().toSec();
  for (const unik_search::Measurement& msg : delivery_.due(now, params_.redeliver_period_s, kMaxHandedAgain)) {
    team_pub_.publish(msg);
  }
  handed_again_ = delivery_.handedAgain();
  pending_ = delivery_.pending();
}

void LcmBridgeNode::diagnoseLink(diagnostic_updater::DiagnosticStatusWrapper& status) {
  const unik::team::LinkStats s = link_.stats();
  if (s.publish_failed > 0) {
    status.summary(diagnostic_msgs::DiagnosticStatus::WARN, "some LCM publishes failed");
  } else if (pending_ > 0 && handed_again_ > 0) {
    status.summary(diagnostic_msgs::DiagnosticStatus::OK, "sharing; handing teammates' measurements over again");
  } else {
    status.summary(diagnostic_msgs::DiagnosticStatus::OK, "sharing over LCM");
  }
  if (!s.clock_warning.empty()) status.mergeSummary(diagnostic_msgs::DiagnosticStatus::WARN, s.clock_warning);
  status.add("LCM", unik::team::lcmVersionInfo());
  status.add("url", url_);
  status.add("robot", params_.robot_id);
  status.add("team size", params_.team_size);
  status.add("boot epoch", boot_epoch_);
  status.add("own offered", s.own_offered);
  status.add("own published", s.own_published);
  status.add("own not sent first-hand (queue full)", s.outbound_dropped);
  status.add("own taken from the estimator's stream", own_from_stream_.load());
  status.add("own refused", own_refused_.load());
  status.add("own echoes dropped", s.own_echoes);
  status.add("publish failures", s.publish_failed);
  status.add("heartbeats sent", s.heartbeats_sent);
  status.add("requests sent", s.requests_sent);
  status.add("re-offers sent", s.reoffers_sent);
  status.add("senders checked by receiver MAC", s.verified_by_receiver_mac);
  status.add("senders checked by signature", s.verified_by_signature);
  status.add("budget bytes sent", s.budget_bytes_sent);
  status.add("measurements stored", s.stored);
  status.add("handed to the estimator", handed_over_.load());
  status.add("handed over again", handed_again_.load());
  status.add("awaiting integration", pending_.load());
  status.add("estimator restarts seen", estimator_restarts_.load());
  status.add("duplicates dropped", s.duplicates());
  status.add("operator commands accepted", s.operator_accepted);
  status.add("operator sequence", s.operator_sequence);
  for (const auto& [n, sequence] : s.operator_sequences) {
    status.add("operator " + std::to_string(n) + " sequence", sequence);
  }
  status.add("roster version", s.roster_version);
  status.add("roster updates adopted", s.roster_updates);
  status.add("clock behind the operator's [s]", s.clock_behind_operator_s);
  if (!s.clock_warning.empty()) status.add("clock warning", s.clock_warning);
  status.add("operator duplicates", s.operator_duplicates);
  status.add("operator commands re-sent", s.operator_resent);
  addCounts(status, "operator commands rejected", s.operator_rejected);
  if (!s.operator_last_rejected.empty()) status.add("operator command last rejected", s.operator_last_rejected);
  addCounts(status, "rejected unauthenticated", s.rejected_unauthenticated);
  addCounts(status, "rejected outside the team", s.rejected_foreign);
}

void LcmBridgeNode::diagnosePeer(int robot, diagnostic_updater::DiagnosticStatusWrapper& status) {
  const unik::team::LinkStats s = link_.stats();
  const unik::team::PeerStats& peer = s.peers.at(robot);
  const double ago = peer.last_heard_us > 0 ? 1e-6 * static_cast<double>(unik::team::nowMicros() - peer.last_heard_us)
                                            : -1.0;
  if (peer.last_heard_us == 0) {
    status.summary(diagnostic_msgs::DiagnosticStatus::STALE, "never heard");
  } else if (ago > params_.peer_stale_s) {
    status.summaryf(diagnostic_msgs::DiagnosticStatus::STALE, "silent for %.0f s", ago);
  } else if (peer.gaps > 0) {
    status.summaryf(diagnostic_msgs::DiagnosticStatus::WARN, "missing %lu of its measurements (catching up)",
                    static_cast<unsigned long>(peer.gaps));
  } else {
    status.summary(diagnostic_msgs::DiagnosticStatus::OK, "in touch");
  }
  status.add("received", peer.received);
  status.add("duplicates", peer.duplicates);
  status.add("gaps", peer.gaps);
  status.add("heartbeats", peer.heartbeats);
  status.add("requests", peer.requests);
  if (peer.has_status) {
    status.add("mission state", unik::team::missionStateName(peer.status.mission_state));
    status.add("P(done)", peer.status.probability_done);
    status.add("measurements own", peer.status.measurements_own);
    status.add("operator sequence", peer.status.operator_sequence);
    if (peer.status.pose_valid) {
      status.addf("pose [m, m, rad]", "%.2f %.2f %.3f", peer.status.x, peer.status.y, peer.status.yaw);
    } else {
      status.add("pose [m, m, rad]", "unknown");
    }
  }
  if (ago >= 0.0) {
    status.addf("last heard [s ago]", "%.1f", ago);
  } else {
    status.add("last heard [s ago]", "never");
  }
  addCounts(status, "rejected", peer.rejected);
}

unik_search::TeamStatus LcmBridgeNode::teamStatus() const {
  const unik::team::LinkStats s = link_.stats();
  const int64_t now_us = unik::team::nowMicros();
  unik_search::TeamStatus msg;
  msg.header.stamp = ros::Time::now();
  msg.robot_id = params_.robot_id;
  msg.team_size = params_.team_size;
  msg.peer_stale_after = params_.peer_stale_s;
  for (const auto& [id, peer] : s.peers) {
    unik_search::PeerStatus p;
    p.robot_id = id;
    p.heard = peer.last_heard_us > 0;
    p.heard_ago = p.heard ? 1e-6 * static_cast<double>(now_us - peer.last_heard_us) : 0.0;
    p.stale = !p.heard || p.heard_ago > params_.peer_stale_s;
    p.received = peer.received;
    p.duplicates = peer.duplicates;
    p.gaps = peer.gaps;
    p.heartbeats = peer.heartbeats;
    for (const auto& [reason, n] : peer.rejected) p.rejected += n;
    p.link_loss = peer.heartbeat_loss.loss();
    p.mission_state_name = unik::team::missionStateName(unik::team::kMissionStateUnknown);
    p.measurements_own = -1;
    if (peer.has_status) {  // its latest heartbeat (version 3)
      p.pose_valid = peer.status.pose_valid;
      p.x = peer.status.x;
      p.y = peer.status.y;
      p.yaw = peer.status.yaw;
      p.mission_state = static_cast<uint8_t>(peer.status.mission_state);
      p.mission_state_name = unik::team::missionStateName(peer.status.mission_state);
      p.measurements_own = static_cast<int32_t>(std::min<int64_t>(peer.status.measurements_own, INT32_MAX));
      p.probability_done = peer.status.probability_done;
    } else {
      p.probability_done = -1.0;
    }
    msg.peers.push_back(p);
  }
  return msg;
}

std::string LcmBridgeNode::statsJson() const {
  const unik::team::LinkStats s = link_.stats();
  std::string peers = "{";
  const char* sep = "";
  for (const auto& [id, p] : s.peers) {
    peers += std::string(sep) + "\"" + std::to_string(id) + "\": {\"received\": " + std::to_string(p.received) +
             ", \"duplicates\": " + std::to_string(p.duplicates) + ", \"gaps\": " + std::to_string(p.gaps) +
             ", \"heartbeats\": " + std::to_string(p.heartbeats) + ", \"requests\": " + std::to_string(p.requests) +
             ", \"last_heard_utime\": " + std::to_string(p.last_heard_us) +
             ", \"mission_state\": \"" + unik::team::missionStateName(p.status.mission_state) +
             "\", \"measurements_own\": " + std::to_string(p.status.measurements_own) +
             ", \"operator_sequence\": " + std::to_string(p.status.operator_sequence) + ", \"rejected\": " +
             unik::team::countsJson(p.rejected) + "}";
    sep = ", ";
  }
  peers += "}";
  return "{\"robot\": " + std::to_string(params_.robot_id) + ", \"boot_epoch\": " + std::to_string(boot_epoch_) +
         ", \"lcm\": \"" + unik::team::lcmVersionInfo() + "\", \"own_offered\": " + std::to_string(s.own_offered) +
         ", \"own_published\": " + std::to_string(s.own_published) +
         ", \"own_from_estimator_stream\": " + std::to_string(own_from_stream_.load()) +
         ", \"own_echoes\": " + std::to_string(s.own_echoes) +
         ", \"publish_failed\": " + std::to_string(s.publish_failed) +
         ", \"heartbeats_sent\": " + std::to_string(s.heartbeats_sent) +
         ", \"requests_sent\": " + std::to_string(s.requests_sent) +
         ", \"reoffers_sent\": " + std::to_string(s.reoffers_sent) +
         ", \"verified_by_receiver_mac\": " + std::to_string(s.verified_by_receiver_mac) +
         ", \"verified_by_signature\": " + std::to_string(s.verified_by_signature) +
         ", \"budget_bytes_sent\": " + std::to_string(s.budget_bytes_sent) +
         ", \"handed_to_estimator\": " + std::to_string(handed_over_.load()) +
         ", \"handed_over_again\": " + std::to_string(handed_again_.load()) +
         ", \"awaiting_integration\": " + std::to_string(pending_.load()) +
         ", \"estimator_restarts\": " + std::to_string(estimator_restarts_.load()) +
         ", \"duplicates_dropped\": " + std::to_string(s.duplicates()) +
         ", \"operator_accepted\": " + std::to_string(s.operator_accepted) +
         ", \"operator_sequence\": " + std::to_string(s.operator_sequence) +
         ", \"operator_duplicates\": " + std::to_string(s.operator_duplicates) +
         ", \"operator_resent\": " + std::to_string(s.operator_resent) +
         ", \"operator_rejected\": " + unik::team::countsJson(s.operator_rejected) +
         ", \"rejected\": " + unik::team::countsJson(s.rejectedAll()) + ", \"peers\": " + peers + "}\n";
}

}  // namespace unik::node
