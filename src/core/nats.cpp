#include "unik_search/core/nats.hpp"

#include <cmath>
#include <stdexcept>

#include "unik_search/core/operator_observation.hpp"

namespace unik {

std::string NatsParams::validate() const {
  if (!(a >= 0.0) || !std::isfinite(a)) return "nats a must be >= 0";
  if (!(b > 0.0) || !std::isfinite(b)) return "nats b must be > 0";
  if (em_iterations < 1 || em_iterations > 10000) return "nats em_iterations must be in [1, 10000]";
  if (!(initial_gamma > 0.0) || !std::isfinite(initial_gamma)) return "nats initial_gamma must be > 0";
  return detection.validate();
}

NatsEstimator::NatsEstimator(const GridGeometry& grid, const NatsParams& params)
    : grid_(grid), params_(params) {
  const std::string error = params.validate();
  if (!error.empty()) throw std::invalid_argument("NATS parameters: " + error);
  precision_sum_ = Eigen::VectorXd::Zero(grid.cellCount());
  weighted_sum_ = Eigen::VectorXd::Zero(grid.cellCount());
}

std::unique_ptr<Estimator> NatsEstimator::clone() const {
  return std::make_unique<NatsEstimator>(*this);
}

void NatsEstimator::integrate(const Measurement& measurement) {
  if (isOperatorObservation(measurement)) {
    // One row observing beta_cell = 1 or 0 with variance (1 - c)^2.
    const double variance = operatorRowVariance(measurement);
    precision_sum_[measurement.cells[0]] += 1.0 / variance;
    weighted_sum_[measurement.cells[0]] += operatorRowValue(measurement) / variance;
    ++integrated_;
    stale_ = true;
    return;
  }
  for (size_t q = 0; q < measurement.cells.size(); ++q) {
    const double visibility = rowVisibility(measurement, q);
    if (!(visibility > 0.0)) continue;  // hidden: adds nothing
    const double variance = params_.detection.variance(measurement.ranges[q]);
    if (visibility < 1.0) {
      // Seen v of its cell: y = v beta + n, Var n = sigma^2 + v (1 - v), as
      // UnIK's rows (docs/sensor_model.md, "Visibility").
      const double mixed = variance + visibility * (1.0 - visibility);
      precision_sum_[measurement.cells[q]] += visibility * visibility / mixed;
      weighted_sum_[measurement.cells[q]] += visibility * measurement.y[q] / mixed;
      continue;
    }
    precision_sum_[measurement.cells[q]] += 1.0 / variance;
    weighted_sum_[measurement.cells[q]] += measurement.y[q] / variance;
  }
  ++integrated_;
  stale_ = true;
}

const NatsPosterior& NatsEstimator::posterior() const {
  if (stale_) {
    posterior_ = computePosterior();
    stale_ = false;
  }
  return posterior_;
}

NatsPosterior NatsEstimator::computePosterior() const {
  const int m = grid_.cellCount();
  // EM of the reference getPosterior(): Sig = (X^T D^-1 X + Gamma^-1)^-1,
  // beta = Sig X^T D^-1 y, gamma_i = (2b + beta_i^2 + Sig_ii) / (1 + 2a); all
  // diagonal here. A gamma below 1e-8 prunes its cell to 0 for good.
  Eigen::VectorXd gamma = Eigen::VectorXd::Constant(m, params_.initial_gamma);
  Eigen::VectorXd used_gamma = gamma;
  Eigen::VectorXd variance(m);
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(m);
  std::vector<bool> pruned(m, false);
  for (int iteration = 0; iteration < params_.em_iterations; ++iteration) {
    used_gamma = gamma;
    for (int i = 0; i < m; ++i) {
      variance[i] = 1.0 / (precision_sum_[i] + 1.0 / gamma[i]);
      const double beta = variance[i] * weighted_sum_[i];
      gamma[i] = (2.0 * params_.b + beta * beta + variance[i]) / (1.0 + 2.0 * params_.a);
      if (!pruned[i]) mean[i] = beta;
      if (gamma[i] < 1e-8) {
        gamma[i] = 1e-8;
        mean[i] = 0.0;
        pruned[i] = true;
      }
    }
  }
  return {mean, variance, used_gamma};
}

double NatsEstimator::probabilityDone() const {
  return gaussianProbabilityDone(mean(), varianceDiagonal(), support());
}

}  // namespace unik
