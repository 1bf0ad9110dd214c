#include "unik_search/core/estimator.hpp"

#include <cstdio>

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

#include "unik_search/core/operator_observation.hpp"

namespace unik {

std::vector<int> estimatedSupport(const Eigen::VectorXd& mean) {
  std::vector<int> support;
  if (mean.size() == 0) return support;
  const double threshold = mean.maxCoeff() / 2.0;
  if (!(mean.maxCoeff() > 0.0)) return support;
  for (int i = 0; i < mean.size(); ++i) {
    if (mean[i] > threshold) support.push_back(i);
  }
  return support;
}

std::vector<int> Estimator::support() const { return estimatedSupport(mean()); }

double Estimator::probabilityDone() const { return std::numeric_limits<double>::quiet_NaN(); }

namespace {
// log P(N(0, 1) <= z), accurate in the lower tail (erfc, not 1 - erf).
double logStandardNormalCdf(double z) { return std::log(0.5 * std::erfc(-z / std::sqrt(2.0))); }
}  // namespace

double gaussianProbabilityDone(const Eigen::VectorXd& mean, const Eigen::VectorXd& variance,
                               const std::vector<int>& support) {
  if (mean.size() == 0) return 1.0;
  const double threshold = mean.maxCoeff() / 2.0;
  std::vector<unsigned char> reported(static_cast<size_t>(mean.size()), 0);
  for (int cell : support) reported[static_cast<size_t>(cell)] = 1;
  double log_done = 0.0;
  for (Eigen::Index i = 0; i < mean.size(); ++i) {
    // z: how many SDs the cell's value lies on the reported side of the threshold.
    const double margin = reported[static_cast<size_t>(i)] ? mean[i] - threshold : threshold - mean[i];
    const double sd = std::sqrt(std::max(variance[i], 0.0));
    if (sd == 0.0) {
      if (!(margin > 0.0 || (margin == 0.0 && !reported[static_cast<size_t>(i)]))) return 0.0;
      continue;
    }
    log_done += logStandardNormalCdf(margin / sd);
  }
  return std::exp(log_done);
}

bool supportMatches(const std::vector<int>& support, const std::vector<int>& true_targets) {
  std::vector<int> truth = true_targets;
  std::sort(truth.begin(), truth.end());
  return support == truth;
}

bool fullRecovery(const Eigen::VectorXd& mean, const std::vector<int>& true_targets) {
  return supportMatches(estimatedSupport(mean), true_targets);
}

bool fullRecovery(const Estimator& estimator, const std::vector<int>& true_targets) {
  return supportMatches(estimator.support(), true_targets);
}

bool CanonicalKey::operator<(const CanonicalKey& other) const {
  return std::make_tuple(sequence, agent_id, operator_observation) <
         std::make_tuple(other.sequence, other.agent_id, other.operator_observation);
}

CanonicalKey canonicalKey(const Measurement& measurement) {
  return {measurement.sequence, measurement.agent_id, isOperatorObservation(measurement)};
}

bool canonicallyBefore(const Measurement& a, const Measurement& b) { return canonicalKey(a) < canonicalKey(b); }

bool writeBeliefCsv(const std::string& path, const Estimator& estimator) {
  FILE* f = std::fopen(path.c_str(), "w");
  if (!f) return false;
  const Eigen::VectorXd mean = estimator.mean();
  const Eigen::VectorXd variance = estimator.varianceDiagonal();
  std::fprintf(f, "cell,mean,variance\n");
  for (Eigen::Index i = 0; i < mean.size(); ++i) {
    std::fprintf(f, "%ld,%.17g,%.17g\n", static_cast<long>(i), mean[i], variance[i]);
  }
  return std::fclose(f) == 0;
}

}  // namespace unik
