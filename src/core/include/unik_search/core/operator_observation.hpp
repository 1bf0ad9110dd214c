#pragma once
// An operator's confirm or reject of one cell ("that is a person" / "that is
// a tree stump"), carried as a Measurement so that it reaches every estimator,
// the planner's replica, the durable log and unik_replay like any other:
// one row, the cell itself at range 0 (no sensor's field of view holds range
// 0: fields of view are (0, max_range]), y = c for confirm and 1 - c for
// reject, where c in (0.5, kMaxOperatorConfidence] is the operator's stated
// confidence of being right. Each method reads it as (docs/operator.md):
//  - UnIK, LU, NATS: a row observing beta_cell = 1 (confirm) or 0 (reject)
//    exactly, no location uncertainty, with noise variance (1 - c)^2 (the
//    operator's standard deviation is the probability of being wrong);
//  - occupancy: the likelihood ratio c / (1 - c) (confirm) or (1 - c) / c
//    (reject): log-odds += +-logit(c).
#include <cstdint>
#include <vector>

#include "unik_search/core/measurement.hpp"

namespace unik {

// Bounds of the stated confidence: above 0.5 (else it says nothing), at most
// 1 - 1e-4 (a Kalman row variance of 1e-8 keeps S well conditioned).
constexpr double kMaxOperatorConfidence = 0.9999;
bool validOperatorConfidence(double confidence);

// The observation of `cell` by `agent_id`'s operator channel (sequence: its
// identity within the robot's operator observations).
Measurement operatorObservation(int agent_id, uint64_t sequence, int cell, bool target, double confidence);
// One row at range exactly 0.
bool isOperatorObservation(const Measurement& m);
// What an operator observation says (only for isOperatorObservation).
bool operatorSaysTarget(const Measurement& m);
double operatorConfidence(const Measurement& m);
// Kalman methods: the row's value (1 or 0) and its noise variance (1 - c)^2.
double operatorRowValue(const Measurement& m);
double operatorRowVariance(const Measurement& m);
// Occupancy: log p(report | beta = 1) - log p(report | beta = 0) = +-logit(c).
double operatorLogLikelihoodRatio(const Measurement& m);

// The operator's no-go cells (no robot may stand in one): planners exclude
// them, with the robot's unreachable cells, at their next decision.
class NoGoCells {
 public:
  // Each returns whether the set changed. clear({}) clears every cell.
  bool add(const std::vector<int>& cells);
  bool clear(const std::vector<int>& cells);
  const std::vector<int>& cells() const { return cells_; }  // sorted, unique
  // Sorted union with `other` (any order, duplicates allowed).
  std::vector<int> unionWith(const std::vector<int>& other) const;

 private:
  std::vector<int> cells_;
};

}  // namespace unik
