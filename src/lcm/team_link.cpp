#include "unik_search/lcm/team_link.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include <unik_lcm/heartbeat_t.hpp>
#include <unik_lcm/measurement_t.hpp>
#include <unik_lcm/operator_command_t.hpp>
#include <unik_lcm/request_t.hpp>

#include "unik_search/core/operator_observation.hpp"

namespace unik::team {

int64_t nowMicros() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::string TeamLinkParams::validate() const {
  if (team_size < 1 || team_size > std::numeric_limits<int16_t>::max()) {
    return "team_size must be in [1, 32767]";
  }
  if (robot_id < -1 || robot_id >= team_size) {
    return "robot_id " + std::to_string(robot_id) + " is neither in the team of " +
           std::to_string(team_size) + " nor -1 (an observer)";
  }
  if (boot_epoch <= 0) return "boot_epoch must be positive";
  const std::string grid_error = grid.validate();
  if (!grid_error.empty()) return grid_error;
  if (max_rows < 0 || max_rows > unik_lcm::measurement_t::MAX_ROWS) {
    return "max_rows " + std::to_string(max_rows) + ": a packet carries at most " +
           std::to_string(unik_lcm::measurement_t::MAX_ROWS) + " rows";
  }
  if (channel_prefix.empty() || channel_prefix.size() > 40) {
    return "channel_prefix must have 1 to 40 characters";
  }
  if (inbound_capacity < 1 || outbound_capacity < 1 || reoffer_capacity < 1 ||
      store_capacity < 1) {
    return "queue capacities must be >= 1";
  }
  if (!(heartbeat_period_s > 0.0) || !(request_period_s > 0.0)) {
    return "heartbeat_period_s and request_period_s must be > 0";
  }
  if (!(budget_bytes_per_s >= 0.0) || budget_bytes_per_s > 1e9) {
    return "budget_bytes_per_s must be in [0, 1e9]";
  }
  if (!(reoffer_suppress_s >= 0.0)) return "reoffer_suppress_s must be >= 0";
  if (max_epochs_per_robot < 1) return "max_epochs_per_robot must be >= 1";
  if (!(source_expiry_s > 0.0)) return "source_expiry_s must be > 0";
  if (request_ranges_per_source < 1 || request_ranges_per_source > unik_lcm::request_t::MAX_RANGES) {
    return "request_ranges_per_source must be in [1, " + std::to_string(unik_lcm::request_t::MAX_RANGES) + "]";
  }
  if (sequence_window < 1 || sequence_window > std::numeric_limits<int32_t>::max()) {
    return "sequence_window must be in [1, 2^31)";
  }
  if (!(operator_max_age_s > 0.0) || !(operator_max_skew_s >= 0.0) || !(operator_resend_suppress_s >= 0.0)) {
    return "operator_max_age_s must be > 0, operator_max_skew_s and operator_resend_suppress_s >= 0";
  }
  if (operator_store_capacity < 1 || operator_resend_per_heartbeat < 0) {
    return "operator_store_capacity must be >= 1 and operator_resend_per_heartbeat >= 0";
  }
  if (!(signature_checks_per_s >= 0.0) || !(signature_burst >= 1.0) || signature_checks_per_s > 1e6 ||
      signature_burst > 1e6) {
    return "signature_checks_per_s must be in [0, 1e6] and signature_burst in [1, 1e6]";
  }
  if (operator_sequence_window < 1 || operator_sequence_window > kMaxOperatorSequence) {
    return "operator_sequence_window must be in [1, 2^40)";
  }
  return {};
}

void HeartbeatLoss::note(int64_t boot_epoch, int64_t counter) {
  if (heard == 0 || boot_epoch != epoch) {
    epoch = boot_epoch;
    first = counter;
    heard = 0;
  }
  last = counter;
  ++heard;
}

double HeartbeatLoss::loss() const {
  if (heard < 2 || last < first) return -1.0;
  const double sent = static_cast<double>(last - first + 1);
  return std::clamp(1.0 - static_cast<double>(heard) / sent, 0.0, 1.0);
}

uint64_t LinkStats::duplicates() const {
  uint64_t total = 0;
  for (const auto& [id, peer] : peers) total += peer.duplicates;
  return total;
}

Counts LinkStats::rejectedAll() const {
  Counts all = rejected_unauthenticated;
  for (const auto& [reason, n] : rejected_foreign) all[reason] += n;
  for (const auto& [reason, n] : operator_rejected) all[reason] += n;
  for (const auto& [id, peer] : peers) {
    for (const auto& [reason, n] : peer.rejected) all[reason] += n;
  }
  return all;
}

namespace {
const TeamLinkParams& validated(const TeamLinkParams& params, const Authenticator& auth) {
  const std::string error = params.validate();
  if (!error.empty()) throw std::invalid_argument("team link: " + error);
  // Per-robot signatures are required: no team-key-only mode.
  if (!auth.hasRoster()) {
    throw std::invalid_argument("team link: no roster of the mission (robot id -> public key) was given");
  }
  if (!params.observer() && !auth.canSignAs(params.robot_id)) {  // an observer signs nothing
    throw std::invalid_argument("team link: no robot key of robot " + std::to_string(params.robot_id) +
                                " (its own Ed25519 secret key) was given");
  }
  if (!params.observer() && auth.observerId() != kNoReceiver) {
    throw std::invalid_argument("team link: robot " + std::to_string(params.robot_id) +
                                " was given an observer key (only the ground station's observer holds one)");
  }
  return params;
}
}  // namespace

std::string countsJson(const Counts& counts) {
  std::string s = "{";
  const char* sep = "";
  for (const auto& [reason, n] : counts) {
    s += std::string(sep) + "\"" + reason + "\": " + std::to_string(n);
    sep = ", ";
  }
  return s + "}";
}

TeamLink::TeamLink(const TeamLinkParams& params, const Authenticator& auth)
    : params_(validated(params, auth)),
      auth_(auth),
      receiver_(params_.observer() ? auth.observerId() : params_.robot_id),
      meas_channel_(params.measurementChannel()),
      heartbeat_channel_(params.heartbeatChannel()),
      request_channel_(params.requestChannel()),
      operator_channel_(params.operatorChannel()) {
  for (int id = 0; id < params_.team_size; ++id) {
    if (id != params_.robot_id) stats_.peers[id];
  }
  tokens_ = params_.budget_bytes_per_s;
  operators_ = auth.roster().operators;
  stats_.roster_version = auth.roster().version;
}

void TeamLink::countRejected(int robot, const std::string& reason) {
  if (robot >= 0 && robot < params_.team_size && robot != params_.robot_id) {
    ++stats_.peers[robot].rejected[reason];
  } else {
    ++stats_.rejected_foreign[reason];
  }
}

void TeamLink::countRejected(int robot, RejectReason reason) { countRejected(robot, toString(reason)); }

bool TeamLink::insideMission(int64_t utime) const { return auth_.mission().contains(utime); }

bool TeamLink::evictLeastRecentlyActive(int robot, bool adopted_too) {
  // Hearsay first: a teammate's claims never push out what the robot itself signed.
  auto victim = sources_.end();
  for (auto it = sources_.lower_bound(SourceKey{robot, std::numeric_limits<int64_t>::min()});
       it != sources_.end() && it->first.robot == robot; ++it) {
    if (victim == sources_.end() || (victim->second.adopted && !it->second.adopted) ||
        (victim->second.adopted == it->second.adopted &&
         it->second.last_active_us < victim->second.last_active_us)) {
      victim = it;
    }
  }
  if (victim == sources_.end() || (victim->second.adopted && !adopted_too)) return false;
  const SourceKey key = victim->first;
  stored_total_ -= victim->second.stored.size();
  stats_.stored = stored_total_;
  for (auto peer = reoffers_.begin(); peer != reoffers_.end();) {
    PeerReoffers& q = peer->second;
    q.pending.erase(std::remove_if(q.pending.begin(), q.pending.end(),
                                   [&](const Reoffer& r) { return !(r.key < key) && !(key < r.key); }),
                    q.pending.end());
    q.queued.erase(q.queued.lower_bound(Reoffer{key, std::numeric_limits<int64_t>::min()}),
                   q.queued.upper_bound(Reoffer{key, std::numeric_limits<int64_t>::max()}));
    peer = q.pending.empty() ? reoffers_.erase(peer) : std::next(peer);
  }
  sources_.erase(victim);
  --epochs_per_robot_[robot];
  ++stats_.epochs_evicted;
  return true;
}

TeamLink::Source* TeamLink::sourceFor(int robot, int64_t epoch, int64_t now_us, bool adopt) {
  const SourceKey key{robot, epoch};
  auto it = sources_.find(key);
  if (it == sources_.end()) {
    if (!adopt) {
      for (auto s = sources_.lower_bound(SourceKey{robot, std::numeric_limits<int64_t>::min()});
           s != sources_.end() && s->first.robot == robot; ++s) {
        if (s->second.adopted) return nullptr;  // the robot speaks for itself
      }
    }
    if (epochs_per_robot_[robot] >= params_.max_epochs_per_robot && !evictLeastRecentlyActive(robot, adopt)) {
      return nullptr;
    }
    ++epochs_per_robot_[robot];
    it = sources_.emplace(key, Source()).first;
  }
  it->second.adopted = it->second.adopted || adopt;
  it->second.last_active_us = std::max(it->second.last_active_us, now_us);
  return &it->second;
}

bool TeamLink::newerCounter(std::map<int, Counter>& last, int robot, int64_t epoch, int64_t counter,
                            int64_t sender_utime) {
  Counter& c = last[robot];
  auto known = c.highest.find(epoch);
  if (known != c.highest.end() && counter <= known->second) return false;  // accepted before (or older)
  if (epoch != c.epoch) {
    // Another epoch than the current one: a later boot when numbered higher
    // (and never heard), or sent after everything accepted from this robot
    // (its counter file was lost: epochs start at 1 again).
    const bool fresh = sender_utime > c.newest_utime;
    if (!fresh && (known != c.highest.end() || epoch < c.epoch)) return false;
    if (known == c.highest.end()) {
      c.adopted_order.push_back(epoch);
      if (c.adopted_order.size() > static_cast<size_t>(params_.max_epochs_per_robot)) {
        c.highest.erase(c.adopted_order.front());
        c.adopted_order.pop_front();
      }
    }
    c.epoch = epoch;
  }
  c.highest[epoch] = counter;
  c.newest_utime = std::max(c.newest_utime, sender_utime);
  return true;
}

bool TeamLink::spendSignatureCheck(int sender, int64_t now_us) {
  auto it = signature_budgets_.find(sender);
  if (it == signature_budgets_.end()) {
    it = signature_budgets_.emplace(sender, SignatureBudget{params_.signature_burst, now_us}).first;
  }
  SignatureBudget& b = it->second;
  if (now_us > b.last_us) {
    b.tokens = std::min(params_.signature_burst,
                        b.tokens + params_.signature_checks_per_s * 1e-6 * static_cast<double>(now_us - b.last_us));
    b.last_us = now_us;
  }
  if (b.tokens < 1.0) return false;
  b.tokens -= 1.0;
  return true;
}

void TeamLink::storePacket(Source& source, int64_t seq, std::vector<uint8_t> bytes, int64_t sent_us) {
  if (stored_total_ >= params_.store_capacity) return;  // held, just not re-offerable
  Stored& s = source.stored[seq];
  s.bytes = std::move(bytes);
  s.last_sent_us = sent_us;
  ++stored_total_;
  stats_.stored = stored_total_;
}

bool TeamLink::offerOwn(const Measurement& m, int64_t sender_utime, TeamMeasurement* sent,
                        std::string* error) {
  return offerOwn(m, params_.boot_epoch, sender_utime, sent, error);
}

bool TeamLink::offerOwn(const Measurement& m, int64_t boot_epoch, int64_t sender_utime,
                        TeamMeasurement* sent, std::string* error) {
  if (boot_epoch < 0) {
    *error = "boot epoch " + std::to_string(boot_epoch) + " is negative";
    return false;
  }
  if (params_.observer()) {
    *error = "an observer (robot_id -1) takes no measurements of its own";
    return false;
  }
  if (m.agent_id != params_.robot_id) {
    *error = "own measurement has robot id " + std::to_string(m.agent_id) + ", this robot is " +
             std::to_string(params_.robot_id);
    return false;
  }
  const ValidationResult valid = validateMeasurement(m, params_.grid, params_.team_size, params_.max_rows);
  if (!valid.ok()) {
    *error = std::string(toString(valid.error)) + ": " + valid.detail;
    return false;
  }
  if (isOperatorObservation(m)) {
    *error = "an operator observation is never shared: every robot takes the command from the operator channel";
    return false;
  }
  TeamMeasurement tm{m, boot_epoch, sender_utime};
  std::vector<uint8_t> bytes;
  if (!encodeMeasurement(tm, meas_channel_, &auth_, &bytes, error)) return false;
  std::lock_guard<std::mutex> lock(mutex_);
  Source* source = sourceFor(params_.robot_id, boot_epoch, last_tick_us_);
  const int64_t seq = static_cast<int64_t>(m.sequence);
  if (!source->held.insert(seq)) {
    *error = "sequence " + std::to_string(seq) + " was already used in boot epoch " +
             std::to_string(boot_epoch);
    return false;
  }
  source->known_next = std::max(source->known_next, seq + 1);
  storePacket(*source, seq, bytes, 0);
  ++stats_.own_offered;
  if (outbound_.size() >= params_.outbound_capacity) {
    ++stats_.outbound_dropped;
  } else {
    outbound_.push_back(std::move(bytes));
  }
  if (sent) *sent = tm;
  return true;
}

bool TeamLink::restore(const std::vector<uint8_t>& bytes, std::string* error) {
  RejectReason reason;
  std::string detail;
  TeamMeasurement m;
  if (!checkPacket(PacketKind::kMeasurement, bytes.data(), bytes.size(), &reason, &detail)) {
    *error = std::string(toString(reason)) + ": " + detail;
    return false;
  }
  if (!std::equal(auth_.mission().id.begin(), auth_.mission().id.end(), bytes.begin() + kMissionIdOffset)) {
    *error = std::string(toString(RejectReason::kWrongMission)) + ": the packet belongs to another mission";
    return false;
  }
  if (!auth_.verifyTeamPacket(meas_channel_, bytes.data(), bytes.size(), &reason, receiver_)) {
    *error = std::string(toString(reason)) + ": " + senderCheckFailure(reason);
    return false;
  }
  unik_lcm::measurement_t msg;
  if (msg.decode(bytes.data(), 0, static_cast<int>(bytes.size())) != static_cast<int>(bytes.size()) ||
      !fromLcm(msg, &m, error)) {
    if (error->empty()) *error = "does not decode";
    return false;
  }
  const ValidationResult valid =
      validateMeasurement(m.measurement, params_.grid, params_.team_size, params_.max_rows);
  if (!valid.ok()) {
    *error = std::string(toString(valid.error)) + ": " + valid.detail;
    return false;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  Source* source = sourceFor(m.measurement.agent_id, m.boot_epoch, last_tick_us_);
  const int64_t seq = static_cast<int64_t>(m.measurement.sequence);
  if (source->held.insert(seq)) storePacket(*source, seq, bytes, 0);
  source->known_next = std::max(source->known_next, seq + 1);
  return true;
}

bool TeamLink::popOperatorCommand(OperatorCommand* out) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (operator_inbound_.empty()) return false;
  *out = std::move(operator_inbound_.front());
  operator_inbound_.pop_front();
  return true;
}

bool TeamLink::popPeerMeasurement(TeamMeasurement* out) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (inbound_.empty()) return false;
  *out = std::move(inbound_.front());
  inbound_.pop_front();
  return true;
}

void TeamLink::setOwnStatus(const RobotStatus& status) {
  std::lock_guard<std::mutex> lock(mutex_);
  own_status_ = status;
}

void TeamLink::onPacket(const std::string& channel, const uint8_t* data, size_t size, int64_t now_us) {
  PacketKind kind;
  if (channel == meas_channel_) {
    kind = PacketKind::kMeasurement;
  } else if (channel == heartbeat_channel_) {
    kind = PacketKind::kHeartbeat;
  } else if (channel == request_channel_) {
    kind = PacketKind::kRequest;
  } else if (channel == operator_channel_) {
    handleOperator(data, size, now_us);
    return;
  } else {
    std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.rejected_unauthenticated[toString(RejectReason::kUnknownChannel)];
    return;
  }
  // Stateless checks outside the lock: size, lengths, mission, the tag,
  // then the signature of the robot the header names; nothing is decoded
  // before all of them pass.
  RejectReason reason;
  bool ok = authenticated(kind, channel, data, size, &reason);
  // A copy of a measurement already held (or an echo) is dropped before the
  // sender check: it changes nothing but its counter. So is an echo of an
  // own heartbeat or request (multicast loops back; this robot has no entry
  // in its own packets, so it would cost a signature check).
  if (ok && kind == PacketKind::kMeasurement && droppedAsCopy(data)) return;
  if (ok && !params_.observer() && packetRobotId(data) == params_.robot_id) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.own_echoes;
    return;
  }
  // Without this robot's entry from a sender that has one (an insider
  // forcing signature checks): within the sender's budget only, before any
  // of the ~100 us is spent. A robot asks again for what it drops; an
  // observer asks for nothing, so it checks them all.
  if (ok && !params_.observer() && auth_.lacksExpectedEntry(data, size, receiver_)) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!spendSignatureCheck(packetRobotId(data), now_us)) {
      ++stats_.rejected_unauthenticated[toString(RejectReason::kSignatureRateLimited)];
      return;
    }
  }
  // This robot's (observer's) receiver MAC when the packet has one (an
  // observer without a key has no pairwise keys), else the sender's signature.
  Authenticator::SenderCheck how = Authenticator::SenderCheck::kSignature;
  if (ok) ok = auth_.verifySender(channel, data, size, receiver_, &reason, &how);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!ok) {
      ++stats_.rejected_unauthenticated[toString(reason)];
      return;
    }
    ++(how == Authenticator::SenderCheck::kReceiverMac ? stats_.verified_by_receiver_mac
                                                      : stats_.verified_by_signature);
  }
  switch (kind) {
    case PacketKind::kMeasurement: handleMeasurement(std::vector<uint8_t>(data, data + size), now_us); break;
    case PacketKind::kHeartbeat: handleHeartbeat(data, size, now_us); break;
    case PacketKind::kRequest: handleRequest(data, size, now_us); break;
    case PacketKind::kEstimatorConfig:
    case PacketKind::kOperatorCommand: break;
  }
}

void TeamLink::handleOperator(const uint8_t* data, size_t size, int64_t now_us) {
  // Stateless checks outside the lock: packet, mission, tag, content.
  RejectReason reason = RejectReason::kDecodeFailed;
  std::string detail;
  OperatorCommand command;
  bool ok = authenticated(PacketKind::kOperatorCommand, operator_channel_, data, size, &reason, &detail);
  if (ok) {
    unik_lcm::operator_command_t msg{};
    if (msg.decode(data, 0, static_cast<int>(size)) != static_cast<int>(size)) {
      ok = false;
      reason = RejectReason::kDecodeFailed;
    } else if (msg.version != unik_lcm::operator_command_t::VERSION) {
      ok = false;
      reason = RejectReason::kBadVersion;
      detail = "version " + std::to_string(msg.version) + ", this build speaks " +
               std::to_string(unik_lcm::operator_command_t::VERSION);
    } else if (!fromLcm(msg, &command, &detail)) {
      ok = false;
      reason = RejectReason::kUnknownCommand;
    }
  }
  ok = ok && checkOperatorCommand(command, params_.grid, params_.team_size, &reason, &detail);
  if (ok && !insideMission(command.sender_utime)) {
    ok = false;
    reason = RejectReason::kOutsideMission;
  }
  auto refuse = [&](RejectReason why, const std::string& text) {
    ++stats_.operator_rejected[toString(why)];
    stats_.operator_last_rejected = std::string(toString(why)) + (text.empty() ? "" : ": " + text);
  };
  const std::string who = "operator " + std::to_string(command.sender_id) + " sequence " +
                          std::to_string(command.sequence);
  const auto key = std::make_pair(command.sequence, command.sender_id);
  PublicKey operator_key{};
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!ok) {
      refuse(reason, detail);
      return;
    }
    // A re-send of a command held here (the very bytes verified before) is
    // expected: dropped without a second signature check.
    auto held = held_commands_.find(key);
    if (held != held_commands_.end() && held->second.bytes.size() == size &&
        std::equal(held->second.bytes.begin(), held->second.bytes.end(), data)) {
      ++stats_.operator_duplicates;
      return;
    }
    auto listed = operators_.find(command.sender_id);
    if (listed == operators_.end()) {
      refuse(RejectReason::kNotInRoster, "operator " + std::to_string(command.sender_id) +
                                             " is not in the roster (never listed, or revoked by roster version " +
                                             std::to_string(stats_.roster_version) + ")");
      return;
    }
    // Stale, replayed and out-of-window commands are refused before the
    // signature is checked: a forgery costs the signature check (~60 us)
    // only when it would otherwise be applied.
    if (!freshInSequence(command, now_us, &reason, &detail)) {
      refuse(reason, detail);
      return;
    }
    operator_key = listed->second;
  }
  // The operator's own signature outside the lock: nobody but the holder of
  // that operator key (not a robot, not the observer, not the team key)
  // makes it, and a relaying teammate cannot rename or alter it.
  if (!verifyOperatorSignature(operator_key, auth_.mission().id.data(), operator_channel_, data, size)) {
    std::lock_guard<std::mutex> lock(mutex_);
    refuse(RejectReason::kBadSignature, who + " is not signed by that operator's roster key");
    return;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  if (!operators_.count(command.sender_id)) {  // revoked while it was checked
    refuse(RejectReason::kNotInRoster, "operator " + std::to_string(command.sender_id) + " was revoked");
    return;
  }
  if (!freshInSequence(command, now_us, &reason, &detail)) {  // another copy was accepted meanwhile
    refuse(reason, detail);
    return;
  }
  const int64_t receive_minus_send = now_us - command.sender_utime;
  int64_t& lead = operator_clock_lead_us_[command.sender_id];
  lead = std::min(lead, receive_minus_send);
  operator_last_[command.sender_id] = command.sequence;
  if (held_commands_.size() >= params_.operator_store_capacity) held_commands_.erase(held_commands_.begin());
  held_commands_[key] = HeldCommand{std::vector<uint8_t>(data, data + size), command.sender_utime, 0};
  updateOperatorSequence();
  ++stats_.operator_accepted;
  operator_inbound_.push_back(std::move(command));
}

bool TeamLink::freshInSequence(const OperatorCommand& command, int64_t now_us, RejectReason* reason,
                               std::string* detail) const {
  const std::string who = "operator " + std::to_string(command.sender_id) + " sequence " +
                          std::to_string(command.sequence);
  // Freshness by this robot's receive time: its age corrected by how far
  // this clock was seen behind the operator's (never ahead: an old command
  // replayed to a robot with a correct clock stays old).
  const int64_t receive_minus_send = now_us - command.sender_utime;
  auto seen = operator_clock_lead_us_.find(command.sender_id);
  const int64_t lead = seen == operator_clock_lead_us_.end() ? 0 : seen->second;
  const int64_t age_us = receive_minus_send - std::min(lead, receive_minus_send);
  if (age_us > static_cast<int64_t>(params_.operator_max_age_s * 1e6)) {
    *reason = RejectReason::kStaleCommand;
    *detail = who + " was sent " + std::to_string(age_us / 1000000) + " s ago by this robot's clock (operator_max_age " +
              std::to_string(static_cast<int64_t>(params_.operator_max_age_s)) + " s)";
    return false;
  }
  auto last = operator_last_.find(command.sender_id);
  const int64_t last_sequence = last == operator_last_.end() ? 0 : last->second;
  if (command.sequence <= last_sequence) {
    // An old command, or one that came after a newer one and would undo it.
    *reason = RejectReason::kReplayed;
    *detail = who + " after " + std::to_string(last_sequence);
    return false;
  }
  if (command.sequence - last_sequence > params_.operator_sequence_window) {
    *reason = RejectReason::kOutOfWindow;
    *detail = who + " is more than " + std::to_string(params_.operator_sequence_window) +
              " past its last accepted one (" + std::to_string(last_sequence) + "); refused, not adopted";
    return false;
  }
  return true;
}

void TeamLink::updateOperatorSequence() {
  stats_.operator_sequence = 0;
  stats_.operator_sequences.clear();
  for (const auto& [n, key] : operators_) {
    auto last = operator_last_.find(n);
    if (last == operator_last_.end()) continue;
    stats_.operator_sequence += last->second;
    stats_.operator_sequences[n] = last->second;
  }
  int64_t behind_us = 0;
  for (const auto& [n, lead] : operator_clock_lead_us_) behind_us = std::max(behind_us, -lead);
  stats_.clock_behind_operator_s = static_cast<double>(behind_us) * 1e-6;
}

void TeamLink::updateClockWarning(int64_t now_us) {
  if (!auth_.mission().contains(now_us)) {
    stats_.clock_warning = "this robot's clock (utime " + std::to_string(now_us) + ") is outside the mission window [" +
                           std::to_string(auth_.mission().not_before_utime) + ", " +
                           std::to_string(auth_.mission().not_after_utime) +
                           "]: teammates refuse its packets (outside_mission); fix its clock";
  } else if (stats_.clock_behind_operator_s > params_.operator_max_skew_s) {
    char behind[32];
    std::snprintf(behind, sizeof behind, "%.1f", stats_.clock_behind_operator_s);
    stats_.clock_warning = std::string("this robot's clock is ") + behind +
                           " s behind the operator's (its commands are still accepted): fix its clock";
  } else {
    stats_.clock_warning.clear();
  }
}

bool TeamLink::adoptRoster(const Roster& update, std::string* error) {
  const Roster& current = auth_.roster();
  std::lock_guard<std::mutex> lock(mutex_);
  if (update.mission_id != auth_.mission().id) {
    *error = "roster update of another mission";
    return false;
  }
  if (update.version <= stats_.roster_version) {
    *error = "roster update version " + std::to_string(update.version) + " is not newer than version " +
             std::to_string(stats_.roster_version);
    return false;
  }
  if (update.keys != current.keys || update.observers != current.observers) {
    *error = "roster update version " + std::to_string(update.version) +
             " changes robots or observers; this build adopts operator changes only (restart the bridges with it)";
    return false;
  }
  operators_ = update.operators;
  for (auto it = held_commands_.begin(); it != held_commands_.end();) {
    it = operators_.count(it->first.second) ? std::next(it) : held_commands_.erase(it);
  }
  stats_.roster_version = update.version;
  ++stats_.roster_updates;
  updateOperatorSequence();
  return true;
}

void TeamLink::queueOperatorResends(int64_t peer_sequence, int64_t now_us) {
  const int64_t max_age_us = static_cast<int64_t>(params_.operator_max_age_s * 1e6);
  const int64_t suppress_us = static_cast<int64_t>(params_.operator_resend_suppress_s * 1e6);
  // The peer's operator_sequence is a sum over operators: it lacks at most
  // `behind` sequences of any one operator, so of each operator the
  // commands past (its last - behind) are the ones it may lack (with one
  // operator: exactly those past the peer's sequence).
  const int64_t behind = stats_.operator_sequence - peer_sequence;
  int queued = 0;
  for (auto it = held_commands_.begin(); it != held_commands_.end() && queued < params_.operator_resend_per_heartbeat;
       ++it) {
    const auto& [sequence, sender] = it->first;
    if (sequence <= operator_last_[sender] - behind) continue;
    HeldCommand& held = it->second;
    const int64_t lead = operator_clock_lead_us_[sender];
    if (now_us - held.sender_utime - lead > max_age_us) continue;  // the peer would refuse it as stale
    if (held.last_sent_us > 0 && now_us - held.last_sent_us < suppress_us) continue;
    held.last_sent_us = now_us;
    operator_resends_.push_back(held.bytes);
    ++queued;
  }
}

bool TeamLink::authenticated(PacketKind kind, const std::string& channel, const uint8_t* data, size_t size,
                             RejectReason* reason, std::string* detail) const {
  if (!checkPacket(kind, data, size, reason, detail)) return false;
  if (!std::equal(auth_.mission().id.begin(), auth_.mission().id.end(), data + kMissionIdOffset)) {
    *reason = RejectReason::kWrongMission;
    return false;
  }
  if (!auth_.verify(channel, data, size)) {
    *reason = RejectReason::kBadMac;
    return false;
  }
  return true;
}

bool TeamLink::droppedAsCopy(const uint8_t* data) {
  const int robot = packetRobotId(data);
  const auto epoch = static_cast<int64_t>(readBigEndian(data + kMeasurementEpochOffset, 8));
  const auto seq = static_cast<int64_t>(readBigEndian(data + kMeasurementSequenceOffset, 8));
  std::lock_guard<std::mutex> lock(mutex_);
  if (robot == params_.robot_id) {
    ++stats_.own_echoes;
    return true;
  }
  auto it = sources_.find(SourceKey{robot, epoch});
  if (it == sources_.end() || !it->second.held.contains(seq)) return false;
  ++stats_.peers[robot].duplicates;  // and no say over re-offers, as in handleMeasurement
  return true;
}

void TeamLink::handleMeasurement(const std::vector<uint8_t>& bytes, int64_t now_us) {
  unik_lcm::measurement_t msg;
  const bool decoded = msg.decode(bytes.data(), 0, static_cast<int>(bytes.size())) ==
                       static_cast<int>(bytes.size());
  std::lock_guard<std::mutex> lock(mutex_);
  if (!decoded) {
    ++stats_.rejected_unauthenticated[toString(RejectReason::kDecodeFailed)];
    return;
  }
  const int robot = msg.robot_id;
  if (robot == params_.robot_id) {
    ++stats_.own_echoes;
    return;
  }
  if (msg.version != unik_lcm::measurement_t::VERSION) {
    countRejected(robot, RejectReason::kBadVersion);
    return;
  }
  TeamMeasurement tm;
  std::string error;
  if (!fromLcm(msg, &tm, &error)) {
    countRejected(robot, msg.sequence < 0 ? RejectReason::kBadSequence : RejectReason::kBadEpoch);
    return;
  }
  const ValidationResult valid =
      validateMeasurement(tm.measurement, params_.grid, params_.team_size, params_.max_rows);
  if (!valid.ok()) {
    countRejected(robot, toString(valid.error));
    return;
  }
  if (isOperatorObservation(tm.measurement)) {
    // Every robot takes the operator's command from the operator channel itself.
    countRejected(robot, RejectReason::kOperatorRelayed);
    return;
  }
  if (!insideMission(tm.sender_utime)) {
    countRejected(robot, RejectReason::kOutsideMission);
    return;
  }
  Source* source = sourceFor(robot, tm.boot_epoch, now_us);
  const int64_t seq = msg.sequence;
  if (seq >= source->held.contiguous() + params_.sequence_window) {
    countRejected(robot, RejectReason::kOutOfWindow);
    return;
  }
  PeerStats& peer = stats_.peers[robot];
  if (source->held.contains(seq)) {
    ++peer.duplicates;  // and no say over re-offers: a replayed copy must not suppress a genuine one
    return;
  }
  if (inbound_.size() >= params_.inbound_capacity) {
    // Not held: heartbeats make it known and a later request fetches it.
    countRejected(robot, RejectReason::kQueueFull);
    source->known_next = std::max(source->known_next, seq + 1);
    return;
  }
  source->held.insert(seq);
  source->known_next = std::max(source->known_next, seq + 1);
  storePacket(*source, seq, bytes, 0);
  tm.packet = bytes;
  inbound_.push_back(std::move(tm));
  ++peer.received;
}

bool TeamLink::acceptControlHeader(bool decoded, int robot, bool known_version, int64_t boot_epoch,
                                   int64_t sender_utime) {
  if (!decoded) {
    ++stats_.rejected_unauthenticated[toString(RejectReason::kDecodeFailed)];
    return false;
  }
  if (robot == params_.robot_id) {
    ++stats_.own_echoes;
    return false;
  }
  if (robot < 0 || robot >= params_.team_size) {
    countRejected(robot, RejectReason::kUnknownRobot);
    return false;
  }
  if (!known_version) {
    countRejected(robot, RejectReason::kBadVersion);
    return false;
  }
  if (boot_epoch <= 0) {
    countRejected(robot, RejectReason::kBadEpoch);
    return false;
  }
  if (!insideMission(sender_utime)) {
    countRejected(robot, RejectReason::kOutsideMission);
    return false;
  }
  return true;
}

void TeamLink::handleHeartbeat(const uint8_t* data, size_t size, int64_t now_us) {
  unik_lcm::heartbeat_t msg{};  // zeros: read only once decoded
  const bool decoded = msg.decode(data, 0, static_cast<int>(size)) == static_cast<int>(size);
  std::lock_guard<std::mutex> lock(mutex_);
  if (!acceptControlHeader(decoded, msg.robot_id, msg.version == unik_lcm::heartbeat_t::VERSION, msg.boot_epoch,
                           msg.sender_utime)) {
    return;
  }
  const int robot = msg.robot_id;
  for (const unik_lcm::source_count_t& s : msg.sources) {
    if (s.robot_id < 0 || s.robot_id >= params_.team_size) {
      countRejected(robot, RejectReason::kUnknownRobot);
      return;
    }
    if (s.boot_epoch < 0) {
      countRejected(robot, RejectReason::kBadEpoch);
      return;
    }
    if (s.contiguous < 0 || s.next < s.contiguous) {
      countRejected(robot, RejectReason::kBadSequence);
      return;
    }
  }
  RobotStatus status;
  std::string status_error;
  if (!fromLcm(msg, &status, &status_error)) {
    countRejected(robot, RejectReason::kBadStatus);
    return;
  }
  if (!newerCounter(heartbeat_counters_, robot, msg.boot_epoch, msg.counter, msg.sender_utime)) {
    countRejected(robot, RejectReason::kReplayed);
    return;
  }
  PeerStats& peer = stats_.peers[robot];
  ++peer.heartbeats;
  peer.last_heard_us = now_us;
  peer.heartbeat_loss.note(msg.boot_epoch, msg.counter);
  peer.has_status = true;
  peer.status = status;
  peer.status_utime = msg.sender_utime;
  if (status.operator_sequence < stats_.operator_sequence) queueOperatorResends(status.operator_sequence, now_us);
  for (const unik_lcm::source_count_t& s : msg.sources) {
    auto known = sources_.find(SourceKey{s.robot_id, s.boot_epoch});
    // What it holds, to refuse its requests for that (own sources too).
    if (known != sources_.end()) known->second.announced[robot] = Announced{msg.boot_epoch, s.contiguous};
    // Own measurements never come back from the network (echoes are dropped).
    if (s.robot_id == params_.robot_id) continue;
    // Listing a source keeps it active only when it says there is more to
    // fetch: it holds up to s.next and this robot lacks `contiguous`.
    const bool more = known == sources_.end() || s.next > known->second.held.contiguous();
    if (!more) continue;
    // Its own sources the robot signs for; another robot's only as hearsay
    // (sourceFor refuses it while that robot has an adopted source here).
    Source* source = sourceFor(s.robot_id, s.boot_epoch, now_us, s.robot_id == robot);
    if (!source) continue;
    const int64_t bound = source->held.contiguous() + params_.sequence_window;
    source->known_next = std::max(source->known_next, std::min<int64_t>(s.next, bound));
  }
  dropAnnouncedReoffers(robot, msg.boot_epoch);
}

void TeamLink::dropAnnouncedReoffers(int robot, int64_t epoch) {
  auto peer = reoffers_.find(robot);
  if (peer == reoffers_.end()) return;
  PeerReoffers& queue = peer->second;
  auto held = [&](const Reoffer& r) {
    const auto& announced = sources_.at(r.key).announced;
    auto it = announced.find(robot);
    return it != announced.end() && it->second.epoch == epoch && r.seq < it->second.contiguous;
  };
  std::deque<Reoffer> kept;
  for (const Reoffer& r : queue.pending) {
    if (held(r)) {
      queue.queued.erase(r);
    } else {
      kept.push_back(r);
    }
  }
  queue.pending.swap(kept);
  if (queue.pending.empty()) reoffers_.erase(peer);
}

void TeamLink::handleRequest(const uint8_t* data, size_t size, int64_t now_us) {
  unik_lcm::request_t msg{};  // zeros: read only once decoded
  const bool decoded = msg.decode(data, 0, static_cast<int>(size)) == static_cast<int>(size);
  std::lock_guard<std::mutex> lock(mutex_);
  if (!acceptControlHeader(decoded, msg.robot_id, msg.version == unik_lcm::request_t::VERSION, msg.boot_epoch,
                           msg.sender_utime)) {
    return;
  }
  const int robot = msg.robot_id;
  for (const unik_lcm::seq_range_t& r : msg.ranges) {
    if (r.first < 0 || r.count < 1 || r.count > unik_lcm::request_t::MAX_COUNT) {
      countRejected(robot, RejectReason::kBadSequence);
      return;
    }
  }
  if (!newerCounter(request_counters_, robot, msg.boot_epoch, msg.counter, msg.sender_utime)) {
    countRejected(robot, RejectReason::kReplayed);
    return;
  }
  PeerStats& peer = stats_.peers[robot];
  ++peer.requests;
  peer.last_heard_us = now_us;
  for (const unik_lcm::seq_range_t& r : msg.ranges) {
    auto it = sources_.find(SourceKey{r.robot_id, r.boot_epoch});
    if (it == sources_.end()) continue;
    Source& source = it->second;
    const int64_t end = int64_t{r.first} + r.count;
    int64_t first = r.first;
    // Not what its latest heartbeat in this epoch said it holds.
    auto announced = source.announced.find(robot);
    if (announced != source.announced.end() && announced->second.epoch == msg.boot_epoch) {
      first = std::max(first, announced->second.contiguous);
      if (first >= end) {
        countRejected(robot, RejectReason::kRequestedHeld);
        continue;
      }
    }
    // Walks what is stored in the range, not the range: the work is bounded
    // by the requester's re-offer queue, whatever count a request names.
    PeerReoffers& queue = reoffers_[robot];
    for (auto stored = source.stored.lower_bound(first);
         stored != source.stored.end() && stored->first < end && queue.pending.size() < params_.reoffer_capacity;
         ++stored) {
      const Reoffer reoffer{it->first, stored->first};
      if (queue.queued.insert(reoffer).second) queue.pending.push_back(reoffer);
    }
    if (queue.pending.empty()) reoffers_.erase(robot);
  }
}

template <typename T>
std::vector<uint8_t> TeamLink::encodeSigned(T& msg, const std::string& channel) const {
  std::fill(std::begin(msg.signature), std::end(msg.signature), 0);
  std::fill(std::begin(msg.tag), std::end(msg.tag), 0);
  std::copy(auth_.mission().id.begin(), auth_.mission().id.end(), std::begin(msg.mission_id));
  setReceivers(auth_, &msg);
  std::vector<uint8_t> bytes(static_cast<size_t>(msg.getEncodedSize()));
  msg.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  auth_.signTeamPacket(channel, bytes.data(), bytes.size());
  return bytes;
}

size_t TeamLink::maxListed(int max_entries) const {
  // Receiver MACs (18 bytes) take the room of sources and ranges (18 bytes each).
  const int receivers = static_cast<int>(auth_.receiversOf(params_.robot_id).size());
  return static_cast<size_t>(std::max(1, max_entries - receivers));
}

std::vector<uint8_t> TeamLink::makeHeartbeat(int64_t now_us) {
  unik_lcm::heartbeat_t msg{};  // zeros: read only once decoded
  msg.version = unik_lcm::heartbeat_t::VERSION;
  msg.robot_id = static_cast<int16_t>(params_.robot_id);
  msg.boot_epoch = params_.boot_epoch;
  msg.counter = heartbeat_counter_++;
  msg.sender_utime = now_us;
  RobotStatus status = own_status_;
  status.operator_sequence = stats_.operator_sequence;
  status.measurements_own = 0;
  std::vector<const std::pair<const SourceKey, Source>*> held;
  for (const auto& entry : sources_) {
    if (entry.first.robot == params_.robot_id) status.measurements_own += entry.second.held.size();
    if (entry.second.held.size() > 0) held.push_back(&entry);
  }
  toLcm(status, &msg);
  // More sources than fit: list a rotating window of them. One source fewer
  // per receiver MAC keeps the heartbeat at most as long as 64 sources
  // without MACs (1345 bytes: one datagram).
  const size_t count = std::min<size_t>(held.size(), maxListed(unik_lcm::heartbeat_t::MAX_SOURCES));
  for (size_t i = 0; i < count; ++i) {
    const auto& [key, source] = *held[(rotation_ + i) % held.size()];
    unik_lcm::source_count_t s;
    s.robot_id = static_cast<int16_t>(key.robot);
    s.boot_epoch = key.epoch;
    s.contiguous = static_cast<int32_t>(std::min<int64_t>(source.held.contiguous(), INT32_MAX));
    s.next = static_cast<int32_t>(std::min<int64_t>(source.held.next(), INT32_MAX));
    msg.sources.push_back(s);
  }
  if (held.size() > count) rotation_ += count;
  msg.num_sources = static_cast<int16_t>(msg.sources.size());
  return encodeSigned(msg, heartbeat_channel_);
}

std::vector<uint8_t> TeamLink::makeRequest(int64_t now_us) {
  unik_lcm::request_t msg{};  // zeros: read only once decoded
  // Round robin over the sources with gaps, each asked for at most
  // request_ranges_per_source ranges, starting one further each request.
  const int64_t expiry_us = static_cast<int64_t>(params_.source_expiry_s * 1e6);
  std::vector<const std::pair<const SourceKey, Source>*> wanting;
  for (const auto& entry : sources_) {
    const Source& source = entry.second;
    if (entry.first.robot == params_.robot_id || source.known_next <= source.held.contiguous()) continue;
    if (now_us - source.last_active_us > expiry_us) continue;  // nobody advertises it any more
    wanting.push_back(&entry);
  }
  const size_t max_ranges = maxListed(unik_lcm::request_t::MAX_RANGES);
  for (size_t i = 0; i < wanting.size(); ++i) {
    const auto& [key, source] = *wanting[(request_rotation_ + i) % wanting.size()];
    const size_t room = std::min<size_t>(max_ranges - msg.ranges.size(),
                                         static_cast<size_t>(params_.request_ranges_per_source));
    if (room == 0) break;
    for (const auto& [first, count] :
         source.held.missing(source.known_next, room, unik_lcm::request_t::MAX_COUNT)) {
      unik_lcm::seq_range_t r;
      r.robot_id = static_cast<int16_t>(key.robot);
      r.boot_epoch = key.epoch;
      r.first = static_cast<int32_t>(first);
      r.count = static_cast<int32_t>(count);
      msg.ranges.push_back(r);
    }
  }
  ++request_rotation_;
  if (msg.ranges.empty()) return {};
  msg.version = unik_lcm::request_t::VERSION;
  msg.robot_id = static_cast<int16_t>(params_.robot_id);
  msg.boot_epoch = params_.boot_epoch;
  msg.counter = request_counter_++;
  msg.sender_utime = now_us;
  msg.num_ranges = static_cast<int16_t>(msg.ranges.size());
  return encodeSigned(msg, request_channel_);
}

void TeamLink::tick(int64_t now_us, PacketSink& sink) {
  struct Out {
    const std::string* channel;
    std::vector<uint8_t> bytes;
    enum { kOwn, kHeartbeat, kRequest, kReoffer, kOperator } what;
  };
  std::vector<Out> out;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (last_tick_us_ > 0 && now_us > last_tick_us_) {
      const double capacity = std::max(params_.budget_bytes_per_s, 1500.0);
      tokens_ = std::min(capacity, tokens_ + params_.budget_bytes_per_s * 1e-6 *
                                                 static_cast<double>(now_us - last_tick_us_));
    }
    last_tick_us_ = now_us;
    updateClockWarning(now_us);
    // An observer sends nothing: it never queues own measurements and
    // answers no requests (the robots re-offer to each other, so it hears those too).
    if (params_.observer()) {
      reoffers_.clear();
      return;
    }
    while (!outbound_.empty()) {
      out.push_back({&meas_channel_, std::move(outbound_.front()), Out::kOwn});
      outbound_.pop_front();
    }
    while (!operator_resends_.empty()) {
      out.push_back({&operator_channel_, std::move(operator_resends_.front()), Out::kOperator});
      operator_resends_.pop_front();
    }
    if (now_us >= next_heartbeat_us_) {
      out.push_back({&heartbeat_channel_, makeHeartbeat(now_us), Out::kHeartbeat});
      next_heartbeat_us_ = now_us + static_cast<int64_t>(params_.heartbeat_period_s * 1e6);
    }
    if (now_us >= next_request_us_ && tokens_ > 0.0) {
      std::vector<uint8_t> request = makeRequest(now_us);
      if (!request.empty()) {
        tokens_ -= static_cast<double>(request.size());
        stats_.budget_bytes_sent += request.size();
        out.push_back({&request_channel_, std::move(request), Out::kRequest});
      }
      next_request_us_ = now_us + static_cast<int64_t>(params_.request_period_s * 1e6);
    }
    const int64_t suppress_us = static_cast<int64_t>(params_.reoffer_suppress_s * 1e6);
    // One re-offer per requester in turn (round robin by robot id).
    while (!reoffers_.empty() && tokens_ > 0.0) {
      auto peer = reoffers_.lower_bound(next_reoffer_peer_);
      if (peer == reoffers_.end()) peer = reoffers_.begin();
      next_reoffer_peer_ = peer->first + 1;
      PeerReoffers& queue = peer->second;
      const Reoffer r = queue.pending.front();
      queue.pending.pop_front();
      queue.queued.erase(r);
      if (queue.pending.empty()) reoffers_.erase(peer);
      Stored& stored = sources_.at(r.key).stored.at(r.seq);
      if (stored.last_sent_us > 0 && now_us - stored.last_sent_us < suppress_us) continue;
      stored.last_sent_us = now_us;
      tokens_ -= static_cast<double>(stored.bytes.size());
      stats_.budget_bytes_sent += stored.bytes.size();
      out.push_back({&meas_channel_, stored.bytes, Out::kReoffer});
    }
  }
  std::vector<bool> sent(out.size());
  for (size_t i = 0; i < out.size(); ++i) sent[i] = sink.publish(*out[i].channel, out[i].bytes);
  std::lock_guard<std::mutex> lock(mutex_);
  for (size_t i = 0; i < out.size(); ++i) {
    if (!sent[i]) {
      ++stats_.publish_failed;
      continue;
    }
    switch (out[i].what) {
      case Out::kOwn: ++stats_.own_published; break;
      case Out::kHeartbeat: ++stats_.heartbeats_sent; break;
      case Out::kRequest: ++stats_.requests_sent; break;
      case Out::kReoffer: ++stats_.reoffers_sent; break;
      case Out::kOperator: ++stats_.operator_resent; break;
    }
  }
}

LinkStats TeamLink::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  LinkStats copy = stats_;
  for (auto& [id, peer] : copy.peers) peer.gaps = 0;
  for (const auto& [key, source] : sources_) {
    auto it = copy.peers.find(key.robot);
    if (it == copy.peers.end()) continue;
    it->second.gaps += static_cast<uint64_t>(source.known_next - source.held.countBelow(source.known_next));
  }
  return copy;
}

std::vector<TeamLink::SourceSummary> TeamLink::sources() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<SourceSummary> out;
  for (const auto& [key, source] : sources_) {
    out.push_back({key.robot, key.epoch, source.held.size(), source.held.contiguous(), source.known_next});
  }
  return out;
}

}  // namespace unik::team
