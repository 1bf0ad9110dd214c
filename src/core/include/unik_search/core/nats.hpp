#pragma once
// NATS (Ghods et al. 2021): sparse Bayesian learning by EM with an
// inverse-gamma hyperprior on per-cell variances, per-row detection variance
// sigma^2(l), no location model. Since every row of X is one-hot,
// X^T diag(1/sigma^2) X is diagonal and the posterior factorizes per cell: we
// keep per-cell sufficient statistics and run EM on them in O(M) per
// iteration, which is exactly what the reference's dense algebra computes.
#include <Eigen/Core>

#include "unik_search/core/estimator.hpp"
#include "unik_search/core/grid.hpp"
#include "unik_search/core/noise.hpp"

namespace unik {

struct NatsParams {
  double a = 0.1;               // inverse-gamma shape hyperparameter
  double b = 1.0;               // inverse-gamma scale hyperparameter
  int em_iterations = 30;       // EM iterations per posterior
  double initial_gamma = 1e8;   // starting prior variance per cell
  DetectionNoiseModel detection;
  std::string validate() const;
};

struct NatsPosterior {
  Eigen::VectorXd mean;      // beta_hat
  Eigen::VectorXd variance;  // diagonal of Sig_beta
  Eigen::VectorXd gamma;     // prior variances of the last E-step
};

class NatsEstimator : public Estimator {
 public:
  NatsEstimator(const GridGeometry& grid, const NatsParams& params);

  void integrate(const Measurement& measurement) override;
  Eigen::VectorXd mean() const override { return posterior().mean; }
  Eigen::VectorXd varianceDiagonal() const override { return posterior().variance; }
  // gaussianProbabilityDone of the posterior's marginals (not calibrated).
  double probabilityDone() const override;
  std::string name() const override { return "nats"; }
  std::unique_ptr<Estimator> clone() const override;

  // Cached; recomputed after each integrate().
  const NatsPosterior& posterior() const;
  // Runs the EM from scratch (what posterior() caches).
  NatsPosterior computePosterior() const;
  // Sum over rows hitting each cell of 1/sigma^2 and of y/sigma^2.
  const Eigen::VectorXd& precisionSum() const { return precision_sum_; }
  const Eigen::VectorXd& weightedSum() const { return weighted_sum_; }
  const NatsParams& params() const { return params_; }

 private:
  GridGeometry grid_;
  NatsParams params_;
  Eigen::VectorXd precision_sum_;
  Eigen::VectorXd weighted_sum_;
  mutable NatsPosterior posterior_;
  mutable bool stale_ = true;
};

}  // namespace unik
