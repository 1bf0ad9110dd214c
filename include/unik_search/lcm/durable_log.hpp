#pragma once
// A robot's durable measurement log in the LCM log format (lcm-logplayer,
// lcm-logger and lcm-spy read it): first an estimator_config_t event on
// kConfigChannel, then one measurement_t event per integrated measurement,
// own and teammates', in integration order, on the team's measurement
// channel (signed with the team key when one is given, so lcm-logplayer can
// feed it to a bridge). Each event is flushed (and by default fdatasync'ed)
// before append() returns.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "unik_search/core/estimator.hpp"
#include "unik_search/lcm/conversions.hpp"

struct _lcm_eventlog_t;

namespace unik {
namespace team {

class Authenticator;

constexpr char kConfigChannel[] = "UNIK_LOG_CONFIG";

struct LogContents {
  EstimatorConfig config;
  std::vector<TeamMeasurement> measurements;  // in log order, duplicates dropped
  std::vector<std::string> warnings;          // skipped events, damaged tail, duplicates
  int64_t events = 0;                         // complete events read, config included
  int64_t valid_bytes = 0;                    // [bytes] end of the last complete event
};

// Reads a durable log. Fails (naming the file and event) when it cannot be
// opened or does not start with a valid config event. Measurement events
// that fail the packet checks, decoding or validateMeasurement against the
// config (or, with `auth`, the tag) are skipped with a warning; a damaged or
// partly written tail ends the read with a warning.
bool readDurableLog(const std::string& path, const Authenticator* auth, LogContents* out,
                    std::string* error);

// Rebuilds the estimator the log describes (core makeEstimator) from its
// first `until` measurements (all when until < 0).
std::unique_ptr<Estimator> rebuildEstimator(const LogContents& log, int64_t until = -1);

class DurableLogWriter {
 public:
  // Opens `path` for appending. An existing log is read first (its config
  // must rebuild the same estimator as `config`, else this fails naming the
  // field), its damaged tail cut off, and its measurements returned in
  // *existing; a missing one is created with the config event.
  static std::unique_ptr<DurableLogWriter> open(const std::string& path,
                                                const EstimatorConfig& config,
                                                const Authenticator* auth, bool sync,
                                                LogContents* existing, std::string* error);
  ~DurableLogWriter();
  DurableLogWriter(const DurableLogWriter&) = delete;
  DurableLogWriter& operator=(const DurableLogWriter&) = delete;

  // Appends one integrated measurement, flushed before returning.
  bool append(const TeamMeasurement& m, int64_t now_us, std::string* error);
  const std::string& path() const { return path_; }

 private:
  DurableLogWriter(std::string path, _lcm_eventlog_t* log, std::string channel,
                   const Authenticator* auth, bool sync);
  bool writeEvent(const std::string& channel, const std::vector<uint8_t>& bytes, int64_t now_us,
                  std::string* error);

  std::string path_;
  _lcm_eventlog_t* log_;
  std::string channel_;
  const Authenticator* auth_;
  bool sync_;
};

// Writes `cell,mean,variance` rows (17 significant digits) of an estimator's
// posterior; false when the file cannot be written.
bool writeBeliefCsv(const std::string& path, const Estimator& estimator);

// The team measurement channel a log's measurements use (default prefix).
std::string defaultMeasurementChannel();

}  // namespace team
}  // namespace unik
