#pragma once
// A robot's durable measurement log in the LCM log format (lcm-logplayer,
// lcm-logger and lcm-spy read it): first an estimator_config_t event on
// kConfigChannel, then one measurement_t event per integrated measurement,
// own and teammates', in integration order, on the team's measurement
// channel (with a key: own ones signed by this robot's key, teammates' as
// the packets their robots signed, so lcm-logplayer can feed it to a bridge). Each event is flushed (and by default fdatasync'ed)
// before append() returns. With a key the config event is signed too (for
// the mission of the key), and a reader with the key verifies every event.
// The file is created 0600; an existing one must belong to this user.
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
  static std::unique_ptr<DurableLogWriter> open(const std::string& path,
                                                const EstimatorConfig& config,
                                                const Authenticator* auth, bool sync,
                                                LogContents* existing, std::string* error);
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
  const std::string& path() const { return path_; }

 private:
  DurableLogWriter(std::string path, _lcm_eventlog_t* log, std::string channel,
                   const Authenticator* auth, bool sync, int robot_id);
  // Creates a new log at `path` holding the config event (and `packets`).
  static std::unique_ptr<DurableLogWriter> create(const std::string& path, const EstimatorConfig& config,
                                                  const Authenticator* auth, bool sync,
                                                  const std::vector<std::vector<uint8_t>>& packets,
                                                  std::string* error);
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
  int64_t chain_index_ = 0;
  std::array<uint8_t, kChainHashBytes> chain_hash_{};
};

// The team measurement channel a log's measurements use (default prefix).
std::string defaultMeasurementChannel();

// Checks a file this robot keeps (its durable log) on an O_NOFOLLOW
// descriptor: a regular file owned by this user; with narrow_mode, a mode
// that lets group or others in is narrowed to 0600 (noted in *warning).
bool checkOwnFile(const std::string& path, bool narrow_mode, std::string* warning, std::string* error);

}  // namespace unik::team
