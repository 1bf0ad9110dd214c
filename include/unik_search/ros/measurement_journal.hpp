#pragma once
// The estimator's durable measurement log: every measurement it integrates,
// own and teammates', appended in integration order and flushed before the
// next (unik_lcm's DurableLogWriter, LCM log format: unik_replay,
// lcm-logplayer and lcm-spy read it). A respawned estimator reloads it and
// continues with the same belief. Also the conversions between messages and
// the team identity (robot, boot epoch, sequence) the LCM layer uses.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <unik_search/Measurement.h>

#include "unik_search/lcm/auth.hpp"
#include "unik_search/lcm/conversions.hpp"
#include "unik_search/lcm/durable_log.hpp"
#include "unik_search/ros/params.hpp"

namespace unik_ros {

// The message with its team identity; sender_utime from header.stamp [us].
// Never fails (content is judged by validateMeasurement later).
unik::team::TeamMeasurement toTeamMeasurement(const unik_search::Measurement& msg);
// Back to a message (header.stamp from sender_utime); fails only when the
// action cannot be converted (see toMessage(Measurement)).
bool toMessage(const unik::team::TeamMeasurement& m, const unik::GridGeometry& grid,
               unik_search::Measurement* msg);

// What a durable log records about the estimator (core makeEstimator inputs).
// Throws ParamError when the estimator cannot keep a log (an observer).
unik::team::EstimatorConfig estimatorConfig(const EstimatorParams& params);

class MeasurementJournal {
 public:
  // Opens params.durable_log (creating missing folders), reading what it
  // already holds into *existing (in log order); a log of another estimator
  // configuration, an unreadable file or a bad key file throws
  // std::runtime_error naming the file. Warnings (a damaged tail cut off,
  // skipped events) go to *warnings.
  MeasurementJournal(const EstimatorParams& params, std::vector<unik::team::TeamMeasurement>* existing,
                     std::vector<std::string>* warnings);

  // Appends one integrated measurement; false with *error when it could not
  // be written (the belief keeps it; the failure is counted).
  bool append(const unik_search::Measurement& msg, std::string* error);

  const std::string& path() const { return path_; }
  bool signedLog() const { return auth_ != nullptr; }
  uint64_t appended() const { return appended_; }
  uint64_t failures() const { return failures_; }

 private:
  std::string path_;
  std::unique_ptr<unik::team::Authenticator> auth_;  // null: unsigned log
  int robot_id_ = -1;  // whose measurements this log signs itself
  std::unique_ptr<unik::team::DurableLogWriter> writer_;
  uint64_t appended_ = 0;
  uint64_t failures_ = 0;
};

}  // namespace unik_ros
