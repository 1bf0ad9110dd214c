#pragma once
// A robot's durable measurement log in the LCM log format (lcm-logplayer,
// lcm-logger and lcm-spy read it): first an estimator_config_t event on
// kConfigChannel, then one measurement_t event per integrated measurement,
// own and teammates', in integration order, on the team's measurement
// channel (with a key: own ones signed by this robot's key, teammates' as
// the packets their robots signed, so lcm-logplayer can feed it to a bridge). Each event is flushed (and by default fdatasync'ed)
// before append() returns. With a key the config event is signed too (for
// the mission of the key, and by the writing robot's own key), and a reader
// with the key verifies every event.
// The file is created 0600; an existing one must belong to this user.
//
// The writer vouches for its log with its own robot key (issue 19: the
// mission MAC alone lets any robot rewrite another's log): the config, a
// checkpoint every checkpoint_every chain records and an end record at a
// clean close() are signed by the robot the config names
// (Authenticator::signAs). A reader with the key refuses a log whose config,
// checkpoints or end record another key signed; what follows the last
// checkpoint is reported unverified; a log without its end record may be
// truncated (unik_replay refuses it unless --allow-truncated; the writer
// reopening its own log after a crash accepts it).
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "unik_search/core/estimator.hpp"
#include "unik_search/lcm/conversions.hpp"

struct _lcm_eventlog_t;

namespace unik::team {

class Authenticator;

constexpr char kConfigChannel[] = "UNIK_LOG_CONFIG";
// After the config and after every measurement event: a chain record
// ("UNIKCHN1", int64 index, BLAKE2b-256 of the previous record's hash and of
// the event before it, tag over kChainChannel), so that deleting,
// reordering or inserting events shows; a reader with the key checks the
// tags too. Bridges never subscribe to it (lcm-logplayer plays it harmlessly).
constexpr char kChainChannel[] = "UNIK_LOG_CHAIN";
constexpr size_t kChainHashBytes = 32;
// Checkpoints and the end record, each right after a chain record:
// ("UNIKCKP1", uint8 kind: 1 checkpoint, 2 end, int16 writer robot id, int64
// index of that chain record, its hash, the writer's Ed25519 signature of
// the bytes before it, tag over kCheckpointChannel), 147 bytes. Not chained
// themselves: each vouches for every event up to the record it names.
constexpr char kCheckpointChannel[] = "UNIK_LOG_CHECKPOINT";
// [chain records] between two checkpoints by default: one Ed25519
// signature (~20 us) per 64 measurements, each of which is fdatasync'ed.
constexpr int kLogCheckpointEvery = 64;

// Grid cells above which a log's config is refused (a dense covariance of
// n^2 doubles: 10000 cells are 800 MB), so a forged config cannot exhaust memory.
constexpr int kMaxLogGridCells = 10000;

struct LogContents {
  EstimatorConfig config;
  std::vector<TeamMeasurement> measurements;  // in log order, duplicates dropped
  std::vector<std::vector<uint8_t>> packets;  // the logged bytes of each measurement (signed with a key)
  std::vector<std::string> warnings;          // skipped events, damaged data, duplicates
  int64_t events = 0;                         // complete events read, config included
  int64_t valid_bytes = 0;                    // [bytes] end of the last complete event
  int64_t skipped = 0;                        // measurement events not used (each has a warning)
  int64_t damaged_bytes = 0;                  // [bytes] unreadable data (tail included)
  int64_t chain_breaks = 0;                   // events deleted, reordered or inserted (each has a warning)
  int64_t chain_index = 0;                    // index of the next chain record
  std::array<uint8_t, kChainHashBytes> chain_hash{};  // hash of the last chain record
  bool damaged_inside = false;                // unreadable data followed by intact events
  bool verified = false;                      // read with a key: config and measurements verified
  // Checkpoints and the end record (with a key: each signed by the writer).
  bool ended = false;                         // the last event is an end record that covers the whole chain
  int64_t end_event = -1;                     // its event index (-1: none)
  int64_t checkpoints = 0;                    // checkpoints and end records that cover their chain record
  // With a key and an unbroken chain: measurements that the last checkpoint
  // (or the end record) covers; the others are unverified (not vouched for
  // by the writer: appended, dropped or reordered by anyone with the
  // mission key would not show). 0 without a key.
  int64_t verified_measurements = 0;
  int64_t last_checkpoint_event = -1;         // event index of that checkpoint (-1: none)
  int64_t checkpoint_chain_index = 0;         // chain index after the last checkpoint read
};

// Reads a durable log. Fails (naming the file and event) when it cannot be
// opened, does not start with a valid config event (with `auth`: signed for
// auth's mission) or configures more than kMaxLogGridCells cells.
// Measurement events that fail the packet checks, decoding or
// validateMeasurement against the config (or, with `auth`, the mission or
// the tag) are skipped with a warning; unreadable bytes are skipped up to
// the next intact event (damaged_inside) or, at the end, ignored as a
// partly written tail, both with a warning. A chain break (an event
// deleted, reordered or inserted; an event without its chain record is
// skipped) is counted in chain_breaks with a warning and sets
// damaged_inside; a final event without its record is a partial tail.
// A checkpoint or end record that fails the mission tag, or names another
// chain record than the last, is a chain break; one that passes the tag
// but is not signed by the robot the config names (nor is the config), a
// config or checkpoint of another robot, fails the read naming the robot
// whose key did sign it (a log rewritten by another robot). A config of an
// earlier build's format fails naming the version and what to do.
// valid_bytes ends before a final end record (the writer cuts it when it
// appends again).
bool readDurableLog(const std::string& path, const Authenticator* auth, LogContents* out,
                    std::string* error);

// Rebuilds the estimator the log describes (core makeEstimator) from its
// first `until` measurements (all when until < 0).
std::unique_ptr<Estimator> rebuildEstimator(const LogContents& log, int64_t until = -1);

class DurableLogWriter {
 public:
  // Opens `path` for appending. An existing log (owned by this user; mode
  // narrowed to 0600 with a warning) is read first: its config must rebuild
  // the same estimator as `config` (else this fails naming the field). A
  // partly written final event is cut off; damage anywhere else moves the
  // file aside to <path>.damaged-<utime> and a new log is written with the
  // config and every intact (with a key: verified) measurement, with a
  // warning naming both files. Its measurements are returned in *existing;
  // a missing log is created (0600) with the config event.
  // With a key, it signs as config.robot_id (auth must hold its key) and
  // writes a checkpoint every checkpoint_every chain records; a log that
  // ended cleanly loses its end record (it is open again). A log without
  // an end record (a crash) is accepted as it is.
  static std::unique_ptr<DurableLogWriter> open(const std::string& path,
                                                const EstimatorConfig& config,
                                                const Authenticator* auth, bool sync,
                                                LogContents* existing, std::string* error,
                                                int checkpoint_every = kLogCheckpointEvery);
  // Destroyed without close(), the log is left as a crash leaves it: no end record.
  ~DurableLogWriter();
  DurableLogWriter(const DurableLogWriter&) = delete;
  DurableLogWriter& operator=(const DurableLogWriter&) = delete;

  // Appends one integrated measurement, flushed before returning; with a
  // key it must be this robot's own (signed with its robot key).
  bool append(const TeamMeasurement& m, int64_t now_us, std::string* error);
  // Appends a teammate's measurement as the very packet its robot signed
  // (with a key: verified first, by this robot's receiver MAC in it when the
  // Authenticator holds this robot's key), so the log and re-offers keep the
  // original signature and receiver MACs.
  bool appendSigned(const std::vector<uint8_t>& packet, int64_t now_us, std::string* error);
  // A clean shutdown: writes the end record (signed with a key, fdatasync'ed
  // when sync); appending afterwards fails. Closing twice does nothing.
  bool close(int64_t now_us, std::string* error);
  const std::string& path() const { return path_; }

 private:
  DurableLogWriter(std::string path, _lcm_eventlog_t* log, std::string channel,
                   const Authenticator* auth, bool sync, int robot_id, int checkpoint_every);
  // Creates a new log at `path` holding the config event (and `packets`).
  static std::unique_ptr<DurableLogWriter> create(const std::string& path, const EstimatorConfig& config,
                                                  const Authenticator* auth, bool sync,
                                                  const std::vector<std::vector<uint8_t>>& packets,
                                                  int checkpoint_every, std::string* error);
  // A checkpoint (end: the end record) for the last chain record.
  bool writeCheckpoint(bool end, int64_t now_us, std::string* error);
  bool writeEvent(const std::string& channel, const std::vector<uint8_t>& bytes, int64_t now_us,
                  std::string* error);
  // The event and its chain record.
  bool writeChained(const std::string& channel, const std::vector<uint8_t>& bytes, int64_t now_us,
                    std::string* error);

  std::string path_;
  _lcm_eventlog_t* log_;
  std::string channel_;
  const Authenticator* auth_;
  bool sync_;
  int robot_id_;  // the log's robot: teammates' packets are checked by its receiver MAC when auth holds its key
  int checkpoint_every_;   // [chain records]
  int64_t chain_index_ = 0;
  std::array<uint8_t, kChainHashBytes> chain_hash_{};
  int64_t checkpointed_index_ = 0;  // chain index after the last record the writer signed for
  bool closed_ = false;
};

// The team measurement channel a log's measurements use (default prefix).
std::string defaultMeasurementChannel();

// Checks a file this robot keeps (its durable log) on an O_NOFOLLOW
// descriptor: a regular file owned by this user; with narrow_mode, a mode
// that lets group or others in is narrowed to 0600 (noted in *warning).
bool checkOwnFile(const std::string& path, bool narrow_mode, std::string* warning, std::string* error);

}  // namespace unik::team
