#pragma once
// Common interface of the inference methods (UnIK, LU, NATS, occupancy).
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "unik_search/core/measurement.hpp"

namespace unik {

class Estimator {
 public:
  virtual ~Estimator() = default;
  // Integrates one measurement that passed validateMeasurement().
  virtual void integrate(const Measurement& measurement) = 0;
  // Posterior mean beta_hat, one value per cell.
  virtual Eigen::VectorXd mean() const = 0;
  // Posterior variance per cell (the diagonal of P).
  virtual Eigen::VectorXd varianceDiagonal() const = 0;
  // Cells reported as holding a target; sorted. Default: estimatedSupport(mean()).
  virtual std::vector<int> support() const;
  // P(done): the probability, under this estimator's own belief, that
  // support() is exactly the set of targets (every target reported, every
  // reported cell a target); what the team's stopping rule compares with
  // 1 - delta (docs/declaration.md). NaN: the method cannot say (the default).
  virtual double probabilityDone() const;
  virtual std::string name() const = 0;
  virtual std::unique_ptr<Estimator> clone() const = 0;
  int measurementsIntegrated() const { return integrated_; }
  // Integrations redone because a measurement arrived out of canonical order
  // (order-dependent estimators only; see canonicalKey).
  virtual long long measurementsReintegrated() const { return 0; }

 protected:
  int integrated_ = 0;
};

// Estimated support {i : beta_hat_i > max(beta_hat) / 2} (the reference
// codes' rule), sorted. Empty when every entry is <= 0.
std::vector<int> estimatedSupport(const Eigen::VectorXd& mean);
// P(done) from independent Gaussian marginals beta_i ~ N(mean_i, variance_i):
// prod over reported cells of P(beta_i > tau) times prod over the others of
// P(beta_i <= tau), tau = max(mean) / 2 taken as fixed (the support rule's
// threshold), summed in log space. The P(done) of UnIK, NATS and LU, whose
// beliefs are over an intensity, not an occupancy: not calibrated
// (docs/declaration.md measures how far off it is).
double gaussianProbabilityDone(const Eigen::VectorXd& mean, const Eigen::VectorXd& variance,
                               const std::vector<int>& support);
// Full recovery: the estimated support equals the true support exactly.
bool fullRecovery(const Eigen::VectorXd& mean, const std::vector<int>& true_targets);
// Whether a sorted support equals the true support (any order).
bool supportMatches(const std::vector<int>& support, const std::vector<int>& true_targets);
// Full recovery by the estimator's own support rule (Estimator::support()).
bool fullRecovery(const Estimator& estimator, const std::vector<int>& true_targets);

// Writes "cell,mean,variance" rows of the estimator's belief (%.17g: the
// doubles exactly); false when the file cannot be written.
bool writeBeliefCsv(const std::string& path, const Estimator& estimator);

// The canonical order of measurements: by sequence, then agent id, then a
// robot's measurements before its operator observations. An estimator whose
// result depends on the order (the occupancy filter) integrates in this order
// whatever the arrival order, so robots, the planner's replica and unik_replay
// that hold the same measurements hold the same belief. Sequence first: the
// robots' counters advance together, so a fresh measurement sorts near the end.
struct CanonicalKey {
  uint64_t sequence = 0;
  int agent_id = 0;
  bool operator_observation = false;
  bool operator<(const CanonicalKey& other) const;
};
CanonicalKey canonicalKey(const Measurement& measurement);
bool canonicallyBefore(const Measurement& a, const Measurement& b);

}  // namespace unik
