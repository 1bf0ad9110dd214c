#include "unik_search/core/estimator.hpp"

#include <algorithm>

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

}  // namespace unik
