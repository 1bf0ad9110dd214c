#pragma once
// The estimator's durable measurement log (core MeasurementJournal) as
// unik_lcm's DurableLogWriter: every measurement it integrates, own and
// teammates', appended in integration order and flushed before the next (LCM
// log format: unik_replay, lcm-logplayer and lcm-spy read it), signed with
// the robot's own key when it has the team's keys. A respawned estimator
// reloads it and continues with the same belief. estimator_node gets it
// through openDurableLogJournal (src/nodes/estimator_node.cpp), so unik_ros
// links no LCM.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "unik_search/core/measurement_journal.hpp"
#include "unik_search/lcm/auth.hpp"
#include "unik_search/lcm/conversions.hpp"
#include "unik_search/lcm/durable_log.hpp"
#include "unik_search/ros/params.hpp"

namespace unik::node {

// What a durable log records about the estimator (core makeEstimator inputs).
// Throws ParamError when the estimator cannot keep a log (an observer).
unik::team::EstimatorConfig estimatorConfig(const EstimatorParams& params);

class DurableLogJournal final : public unik::MeasurementJournal {
 public:
  // Opens params.durable_log (creating missing folders), reading what it
  // already holds into *existing (in log order); a log of another estimator
  // configuration, an unreadable file or a bad key file throws
  // std::runtime_error naming the file. Warnings (a damaged tail cut off,
  // skipped events) go to *warnings.
  DurableLogJournal(const EstimatorParams& params, std::vector<unik::MeasurementRecord>* existing,
                    std::vector<std::string>* warnings);
  // A clean shutdown of the estimator: the log's signed end record (a crash
  // leaves none; reopening accepts either).
  ~DurableLogJournal() override;

  // A teammate's record in a signed log must carry its robot's signed packet
  // (the bridge hands it over): this robot cannot sign for it.
  bool append(const unik::MeasurementRecord& record, std::string* error) override;
  const std::string& path() const override { return path_; }
  bool signedLog() const override { return auth_ != nullptr; }
  uint64_t appended() const override { return appended_; }
  uint64_t failures() const override { return failures_; }

 private:
  std::string path_;
  std::unique_ptr<unik::team::Authenticator> auth_;  // null: unsigned log
  int robot_id_ = -1;  // whose measurements this log signs itself
  std::unique_ptr<unik::team::DurableLogWriter> writer_;
  uint64_t appended_ = 0;
  uint64_t failures_ = 0;
};

// The EstimatorNode's journal opener (estimator_node.hpp JournalOpener).
std::unique_ptr<unik::MeasurementJournal> openDurableLogJournal(const EstimatorParams& params,
                                                                std::vector<unik::MeasurementRecord>* existing,
                                                                std::vector<std::string>* warnings);

}  // namespace unik::node
