#pragma once
// The transport-free heart of the inter-robot bridge: checks, authenticates,
// decodes, validates and deduplicates team packets; keeps what it holds so
// that teammates who missed packets, sat out a blackout or joined late can
// ask for it; heartbeats, requests and re-offers within a bandwidth budget.
// Thread-safe: the robot's side (offerOwn, popPeerMeasurement, stats) never
// waits for the network, only for a short critical section.
#include <cstdint>
#include <deque>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include "unik_search/core/grid.hpp"
#include "unik_search/lcm/auth.hpp"
#include "unik_search/lcm/conversions.hpp"
#include "unik_search/lcm/operator_command.hpp"
#include "unik_search/lcm/packet.hpp"
#include "unik_search/lcm/sequence_set.hpp"

namespace unik::team {

struct TeamLinkParams {
  // -1: an observer (a ground station): it receives and checks everything and
  // sends nothing (no heartbeats, requests or re-offers; no own measurements).
  // With an observer key (Authenticator's observer_key) it checks its own
  // receiver MAC in each packet, else every sender's signature.
  int robot_id = 0;
  int team_size = 1;
  // > 0: numbers this robot's heartbeats and requests (boot_epoch.hpp: a
  // persisted counter and a random nonce). Teammates adopt a new epoch when
  // it is larger or sent after everything they accepted of this robot, so a
  // lost counter file (epochs start low again) does not lock it out.
  int64_t boot_epoch = 0;
  GridGeometry grid;
  int max_rows = 0;  // [cells] largest field of view; 0 skips the check
  std::string channel_prefix = "UNIK_TEAM";  // channels <prefix>_MEAS, _HEARTBEAT, _REQUEST
  size_t inbound_capacity = 4096;  // peers' measurements waiting for the estimator
  size_t outbound_capacity = 256;  // own measurements waiting to be published
  // Re-offers waiting for budget, per requester: requesters are served in
  // turn (round robin), so one that asks for everything cannot starve others.
  size_t reoffer_capacity = 4096;
  size_t store_capacity = 200000;  // measurements kept to answer requests
  double heartbeat_period_s = 1.0;
  double request_period_s = 1.0;
  // [bytes/s] for re-offers and requests together; own new measurements and
  // heartbeats always go out. Bursts up to one second's worth.
  double budget_bytes_per_s = 50000.0;
  // [s] a measurement this robot sent this recently is not re-offered again
  // (copies heard from others never suppress: anyone can replay them).
  double reoffer_suppress_s = 0.5;
  // Epochs tracked per robot; beyond, the least recently active one is
  // evicted (one only heard of from teammates first). A robot's epochs are
  // adopted only from its own signed packets; a teammate's heartbeat may
  // introduce them only while none of that robot is held (a robot this one
  // never heard), never evicting an adopted one. Also: the epochs of a
  // robot remembered for replay checks of its heartbeats and requests.
  int max_epochs_per_robot = 64;
  // [s] a source neither advertised nor heard of this long is no longer requested.
  double source_expiry_s = 60.0;
  // Ranges one request asks of one source (fairness across sources).
  int request_ranges_per_source = 8;
  int64_t sequence_window = int64_t{1} << 20;  // accepted: seq < contiguous + window
  // [checks/s] and [checks] per sender: packets without this robot's entry
  // from a roster robot it shares a pairwise key with (honest packets carry
  // it) are checked by their Ed25519 signature (~100 us) at most at this
  // rate, bursts up to signature_burst; beyond, dropped unverified
  // (signature_rate_limited), and fetched again by request. A robot only:
  // an observer requests nothing, so it checks every one.
  double signature_checks_per_s = 20.0;
  double signature_burst = 20.0;
  // Operator commands (channel <prefix>_OPERATOR): refused as stale when sent
  // longer ago than max_age [s] by this robot's receive time, corrected by
  // how far this clock was seen behind the operator's (the smallest
  // receive-minus-send time of its commands, when negative): a robot whose
  // clock is behind still accepts fresh commands. A clock seen more than
  // max_skew [s] behind is reported (LinkStats::clock_warning), not refused.
  double operator_max_age_s = 60.0;
  double operator_max_skew_s = 5.0;
  // A command whose sequence is more than this past its operator's last
  // accepted one is refused (out_of_window), not adopted: one command can
  // never lock the operator out of the rest of the sequence space.
  int64_t operator_sequence_window = 1024;
  size_t operator_store_capacity = 256;  // accepted commands kept to re-send (oldest dropped)
  // A teammate whose heartbeat shows an older operator_sequence gets at most
  // this many newer commands again per heartbeat, each at most once per
  // operator_resend_suppress_s [s].
  int operator_resend_per_heartbeat = 4;
  double operator_resend_suppress_s = 0.5;

  std::string validate() const;
  bool observer() const { return robot_id == -1; }
  std::string measurementChannel() const { return channel_prefix + "_MEAS"; }
  std::string heartbeatChannel() const { return channel_prefix + "_HEARTBEAT"; }
  std::string requestChannel() const { return channel_prefix + "_REQUEST"; }
  std::string operatorChannel() const { return channel_prefix + "_OPERATOR"; }
};

using Counts = std::map<std::string, uint64_t>;
// {"reason": n, ...}: counts as a JSON object (stats files, diagnostics).
std::string countsJson(const Counts& counts);

// A peer's heartbeat counters run 0, 1, 2, ... within one boot epoch, so the
// counters between the first and the last one heard that never arrived were
// lost on the way (or refused). Counts the peer's latest epoch only.
struct HeartbeatLoss {
  int64_t epoch = 0;
  int64_t first = 0;   // counter of the first heartbeat heard in `epoch`
  int64_t last = -1;   // counter of the latest one
  uint64_t heard = 0;  // heartbeats heard in `epoch`
  // One accepted heartbeat (counters increase within an epoch; a new epoch restarts the count).
  void note(int64_t boot_epoch, int64_t counter);
  // Estimated share of its heartbeats lost, in [0, 1]; -1 while fewer than 2 were heard.
  double loss() const;
};

struct PeerStats {
  uint64_t received = 0;    // measurements taken by this peer, first copies, handed on
  uint64_t duplicates = 0;  // further copies, dropped
  uint64_t gaps = 0;        // its sequences known to exist but not held now
  uint64_t heartbeats = 0;
  uint64_t requests = 0;
  int64_t last_heard_us = 0;  // [us since 1970] its last heartbeat or request; 0: never
  HeartbeatLoss heartbeat_loss;  // link loss estimate from its heartbeat counters
  Counts rejected;            // authenticated packets of this peer dropped, by reason
  bool has_status = false;    // a heartbeat was accepted: status holds its fields
  RobotStatus status;         // what its latest accepted heartbeat says of it
  int64_t status_utime = 0;   // [us since 1970] that heartbeat's sender_utime
};

struct LinkStats {
  std::map<int, PeerStats> peers;  // teammates by robot id
  Counts rejected_unauthenticated;  // dropped before the sender was authenticated
  Counts rejected_foreign;          // authenticated, robot id outside the team
  uint64_t own_offered = 0;         // own measurements accepted by offerOwn
  uint64_t own_published = 0;       // own measurements published first-hand
  uint64_t outbound_dropped = 0;    // own ones not sent first-hand (queue full); re-offered on request
  uint64_t own_echoes = 0;          // own packets looped back, dropped
  uint64_t publish_failed = 0;
  uint64_t heartbeats_sent = 0;
  uint64_t requests_sent = 0;
  uint64_t reoffers_sent = 0;
  uint64_t budget_bytes_sent = 0;  // [bytes] requests and re-offers
  uint64_t stored = 0;
  uint64_t epochs_evicted = 0;      // idle sources dropped to make room for a new epoch
  // Team packets whose sender was checked by this robot's (or observer's)
  // receiver MAC (the fast path) or by the sender's Ed25519 signature (no
  // entry for it, or an observer without a key); copies of held
  // measurements are in neither.
  uint64_t verified_by_receiver_mac = 0;
  uint64_t verified_by_signature = 0;
  uint64_t operator_accepted = 0;    // operator commands accepted (each once)
  uint64_t operator_duplicates = 0;  // further copies of accepted ones (re-sends), dropped
  uint64_t operator_resent = 0;      // commands re-sent to teammates that lacked them
  // The sum over the roster's operators of the highest sequence accepted
  // from each (heartbeat field; with one operator: its highest sequence).
  int64_t operator_sequence = 0;
  std::map<int, int64_t> operator_sequences;  // per roster operator: the highest sequence accepted
  int64_t roster_version = 0;        // the roster version whose operators are trusted now
  uint64_t roster_updates = 0;       // roster updates adopted (adoptRoster)
  // [s] how far this robot's clock was seen behind an operator's (the
  // largest over operators; 0: not behind), and a warning when it is more
  // than operator_max_skew_s behind or outside the mission window.
  double clock_behind_operator_s = 0.0;
  std::string clock_warning;
  Counts operator_rejected;          // operator packets refused, by reason (forgeries included)
  std::string operator_last_rejected;  // the latest refusal: "reason: what was wrong"
  uint64_t duplicates() const;
  Counts rejectedAll() const;  // every rejection, summed by reason
};

// Where packets go (an LCM instance in the bridge, a simulated network in tests).
class PacketSink {
 public:
  virtual ~PacketSink() = default;
  // False when the packet could not be handed to the network.
  virtual bool publish(const std::string& channel, const std::vector<uint8_t>& bytes) = 0;
};

class TeamLink {
 public:
  // Throws std::invalid_argument when params.validate() fails.
  TeamLink(const TeamLinkParams& params, const Authenticator& auth);

  const TeamLinkParams& params() const { return params_; }

  // Own measurement (agent_id == robot_id, a sequence not used before in this
  // epoch): validated, stored, signed and queued for publishing. Fills *sent
  // with its team identity. False with a message when invalid; a full
  // outbound queue still keeps it for re-offers (counted, returns true).
  bool offerOwn(const Measurement& m, int64_t sender_utime, TeamMeasurement* sent,
                std::string* error);
  // The same under the sensing node's own boot epoch (>= 0; 0: it does not
  // number its runs): the bridge keeps the identity the robot's estimator
  // integrated the measurement under.
  bool offerOwn(const Measurement& m, int64_t boot_epoch, int64_t sender_utime,
                TeamMeasurement* sent, std::string* error);
  // A measurement this robot already integrated (durable log after a
  // restart), as the signed packet its sender made: verified with this
  // mission's key, decoded and validated, then held and re-offered as these
  // very bytes; not handed to popPeerMeasurement. False with the reason.
  bool restore(const std::vector<uint8_t>& signed_packet, std::string* error);
  // Next teammate measurement for the estimator, in arrival order.
  bool popPeerMeasurement(TeamMeasurement* out);
  // Next accepted operator command (any target robot), in acceptance order:
  // tagged with the mission key, signed by its roster operator's key,
  // fresh, content checked, each (operator, sequence) once and in
  // increasing sequence per operator, within operator_sequence_window.
  bool popOperatorCommand(OperatorCommand* out);
  // A roster update of this mission (a higher version, already verified by
  // Roster::parse): its operators replace the trusted ones (a revoked
  // operator's commands are refused as not_in_roster from now on, and no
  // longer re-sent). This build adopts operator changes only: an update
  // that adds or removes robots or observers is refused (false, *error
  // names it; restart the bridges with the new roster file).
  bool adoptRoster(const Roster& update, std::string* error);

  // What this robot's next heartbeats say of it (pose, mission state);
  // measurements_own (own sequences held) and operator_sequence (the highest
  // operator command accepted) are the link's own counts, ignored here.
  void setOwnStatus(const RobotStatus& status);

  // One received packet (the network thread).
  void onPacket(const std::string& channel, const uint8_t* data, size_t size, int64_t now_us);
  // Publishes own measurements, and heartbeats, requests and re-offers when due.
  void tick(int64_t now_us, PacketSink& sink);

  LinkStats stats() const;
  // Identity and contiguous/next counts of every source held.
  struct SourceSummary {
    int robot_id;
    int64_t boot_epoch;
    int64_t held;
    int64_t contiguous;
    int64_t known_next;
  };
  std::vector<SourceSummary> sources() const;

 private:
  struct SourceKey {
    int robot;
    int64_t epoch;
    bool operator<(const SourceKey& o) const {
      return robot != o.robot ? robot < o.robot : epoch < o.epoch;
    }
  };
  struct Stored {
    std::vector<uint8_t> bytes;
    int64_t last_sent_us = 0;  // last sent by this robot (0: never)
  };
  // What a teammate's latest heartbeat in its epoch said it holds of a source.
  struct Announced {
    int64_t epoch = 0;       // the teammate's boot epoch then
    int64_t contiguous = 0;  // it holds every sequence below
  };
  struct Source {
    SequenceSet held;
    int64_t known_next = 0;      // sequences below exist (heard of)
    int64_t last_active_us = 0;  // last advertised, received or created
    // Its robot's own signed packet (a measurement, its heartbeat) named
    // it; false: only a teammate's heartbeat did (hearsay).
    bool adopted = false;
    // Ordered: a request's range is answered from what is stored in it.
    std::map<int64_t, Stored> stored;
    std::map<int, Announced> announced;  // by teammate
  };
  // Replay state of one robot's heartbeats (or requests).
  struct Counter {
    int64_t epoch = 0;  // the epoch adopted last
    // [us since 1970] the newest sender_utime accepted, any epoch
    int64_t newest_utime = std::numeric_limits<int64_t>::min();
    // Highest counter accepted per epoch (max_epochs_per_robot remembered;
    // the epoch adopted longest ago is forgotten first).
    std::map<int64_t, int64_t> highest;
    std::deque<int64_t> adopted_order;
  };
  struct Reoffer {
    SourceKey key;
    int64_t seq;
    bool operator<(const Reoffer& o) const { return key < o.key || (!(o.key < key) && seq < o.seq); }
  };
  // One requester's re-offers waiting for budget, in request order.
  struct PeerReoffers {
    std::deque<Reoffer> pending;
    std::set<Reoffer> queued;  // the same, to queue each at most once
  };
  // Sender signature budget (a token bucket on the time onPacket is given).
  struct SignatureBudget {
    double tokens = 0.0;  // [checks]
    int64_t last_us = 0;
  };

  void countRejected(int robot, RejectReason reason);
  void countRejected(int robot, const std::string& reason);
  // The source, created when new (evicting the robot's least recently
  // active one when it has max_epochs_per_robot, one not adopted first);
  // marked active at now_us. adopt: named by its robot's own signed packet.
  // Without adopt (a teammate's hearsay) null when the robot has an adopted
  // source (it speaks for itself) or no room is left without evicting one.
  Source* sourceFor(int robot, int64_t epoch, int64_t now_us, bool adopt = true);
  // False when every source of the robot is adopted and !adopted_too.
  bool evictLeastRecentlyActive(int robot, bool adopted_too);
  bool insideMission(int64_t utime) const;
  // A heartbeat's (request's) (epoch, counter) not accepted before, in an
  // epoch of the robot's that is current, or new: numbered higher or sent
  // after everything accepted from the robot (its own key signed it, so
  // either shows a later boot). Refuses a replay of an accepted packet and
  // a packet of an epoch it left, unless sent after everything since.
  bool newerCounter(std::map<int, Counter>& last, int robot, int64_t epoch, int64_t counter,
                    int64_t sender_utime);
  // Spends one signature check of sender's budget at now_us; false when none is left.
  bool spendSignatureCheck(int sender, int64_t now_us);
  void storePacket(Source& source, int64_t seq, std::vector<uint8_t> bytes, int64_t sent_us);
  // Stateless checks of a packet on `channel`: well formed, this mission's,
  // its tag verifies. Sets *reason to the first that fails.
  bool authenticated(PacketKind kind, const std::string& channel, const uint8_t* data, size_t size,
                     RejectReason* reason, std::string* detail = nullptr) const;
  // An echo of an own measurement or a copy of one held (its tag verified):
  // counted, and true, without the signature check or decoding.
  bool droppedAsCopy(const uint8_t* data);
  void handleMeasurement(const std::vector<uint8_t>& bytes, int64_t now_us);
  // The checks a heartbeat or request passes before its body is read (under
  // mutex_): decoded, not an echo, a team member, this VERSION, an epoch.
  // Counts the first that fails and returns false.
  bool acceptControlHeader(bool decoded, int robot, bool known_version, int64_t boot_epoch,
                           int64_t sender_utime);
  void handleHeartbeat(const uint8_t* data, size_t size, int64_t now_us);
  void handleRequest(const uint8_t* data, size_t size, int64_t now_us);
  // Drops the requester's queued re-offers that its heartbeat (of `epoch`)
  // now says it holds (it asked before it said so).
  void dropAnnouncedReoffers(int robot, int64_t epoch);
  void handleOperator(const uint8_t* data, size_t size, int64_t now_us);
  // Queues held commands newer than a teammate's operator_sequence (under mutex_).
  void queueOperatorResends(int64_t peer_sequence, int64_t now_us);
  // Sources a heartbeat (ranges a request) lists at most: max_entries less
  // one per receiver MAC, at least 1, so the packet stays one datagram.
  size_t maxListed(int max_entries) const;
  std::vector<uint8_t> makeHeartbeat(int64_t now_us);
  std::vector<uint8_t> makeRequest(int64_t now_us);
  template <typename T>
  std::vector<uint8_t> encodeSigned(T& msg, const std::string& channel) const;

  const TeamLinkParams params_;
  const Authenticator& auth_;
  // Whose receiver MAC this link checks: its robot id; an observer's
  // roster id (auth.observerId()), kNoReceiver without an observer key.
  const int receiver_;
  const std::string meas_channel_, heartbeat_channel_, request_channel_;

  mutable std::mutex mutex_;
  std::map<SourceKey, Source> sources_;
  std::map<int, int> epochs_per_robot_;
  std::map<int, Counter> heartbeat_counters_, request_counters_;
  std::deque<TeamMeasurement> inbound_;
  std::deque<std::vector<uint8_t>> outbound_;
  std::map<int, PeerReoffers> reoffers_;  // by requester
  int next_reoffer_peer_ = 0;             // the requester served next (round robin)
  std::map<int, SignatureBudget> signature_budgets_;  // by sender
  struct HeldCommand {
    std::vector<uint8_t> bytes;  // as received (the operator's signature)
    int64_t sender_utime = 0;
    int64_t last_sent_us = 0;  // last re-sent by this robot (0: never)
  };
  // Accepted operator commands by (sequence, sender): re-sent in sequence order.
  std::map<std::pair<int64_t, int>, HeldCommand> held_commands_;
  std::map<int, int64_t> operator_last_;  // per operator: the highest sequence accepted
  std::map<int, PublicKey> operators_;     // the trusted operators' keys (the roster's, then updates')
  // Per operator: the smallest receive-minus-send time [us] of its commands
  // when negative (this clock behind the operator's), else 0.
  std::map<int, int64_t> operator_clock_lead_us_;
  // The heartbeat's operator_sequence and per-operator stats (under mutex_).
  void updateOperatorSequence();
  // A command of a listed operator that is fresh (operator_max_age by this
  // clock, corrected), newer than its operator's last and within
  // operator_sequence_window of it; else *reason and *detail (under mutex_).
  bool freshInSequence(const OperatorCommand& command, int64_t now_us, RejectReason* reason,
                       std::string* detail) const;
  // LinkStats::clock_warning from this clock at now_us (under mutex_).
  void updateClockWarning(int64_t now_us);
  std::deque<OperatorCommand> operator_inbound_;
  std::deque<std::vector<uint8_t>> operator_resends_;
  const std::string operator_channel_;
  LinkStats stats_;
  RobotStatus own_status_;
  size_t stored_total_ = 0;
  int64_t heartbeat_counter_ = 0, request_counter_ = 0;
  int64_t next_heartbeat_us_ = 0, next_request_us_ = 0, last_tick_us_ = 0;
  double tokens_ = 0.0;  // [bytes] budget available now
  size_t rotation_ = 0;          // first source listed in the next heartbeat
  size_t request_rotation_ = 0;  // first source asked in the next request
};

// Current time [us since 1970].
int64_t nowMicros();

}  // namespace unik::team
