#pragma once
// Teammates' measurements the bridge handed to its estimator and has not yet
// seen in the estimator's integration stream. ROS topics are best effort: a
// message published while the estimator restarts (respawn) or before its
// subscription connected is lost, so the bridge hands such measurements over
// again until the estimator shows it holds them. Not thread-safe.
#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include <unik_search/Measurement.h>

#include "unik_search/core/measurement_ledger.hpp"

namespace unik::node {

MeasurementKey keyOf(const unik_search::Measurement& msg);

class DeliveryTracker {
 public:
  explicit DeliveryTracker(size_t capacity) : capacity_(capacity) {}

  // Tracks a measurement handed over at now_s [s]; false (counted as
  // untracked) when `capacity` are already pending.
  bool add(const unik_search::Measurement& msg, double now_s);
  // The estimator holds it: no more hand-overs.
  void acknowledge(const MeasurementKey& key);
  // Up to `max` pending measurements last handed over at least period_s [s]
  // before now_s, oldest first; their hand-over time becomes now_s.
  std::vector<unik_search::Measurement> due(double now_s, double period_s, size_t max);

  size_t pending() const { return entries_.size(); }
  uint64_t acknowledged() const { return acknowledged_; }
  uint64_t untracked() const { return untracked_; }
  uint64_t handedAgain() const { return handed_again_; }

 private:
  struct Entry {
    unik_search::Measurement msg;
    double handed_s = 0.0;
  };
  size_t capacity_;
  std::unordered_map<MeasurementKey, Entry, MeasurementKeyHash> entries_;
  uint64_t acknowledged_ = 0;
  uint64_t untracked_ = 0;
  uint64_t handed_again_ = 0;
};

}  // namespace unik::node
