#include "unik_search/core/operator_observation.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>

namespace unik {

bool validOperatorConfidence(double confidence) {
  return confidence > 0.5 && confidence <= kMaxOperatorConfidence;
}

Measurement operatorObservation(int agent_id, uint64_t sequence, int cell, bool target, double confidence) {
  Measurement m;
  m.agent_id = agent_id;
  m.sequence = sequence;
  m.action.cell = cell;  // the operator "stands" at the cell it judges
  m.cells = {cell};
  m.y = {target ? confidence : 1.0 - confidence};
  m.ranges = {0.0};
  return m;
}

bool isOperatorObservation(const Measurement& m) { return m.ranges.size() == 1 && m.ranges[0] == 0.0; }

bool operatorSaysTarget(const Measurement& m) { return m.y.at(0) > 0.5; }

double operatorConfidence(const Measurement& m) { return std::max(m.y.at(0), 1.0 - m.y.at(0)); }

double operatorRowValue(const Measurement& m) { return operatorSaysTarget(m) ? 1.0 : 0.0; }

double operatorRowVariance(const Measurement& m) {
  const double wrong = 1.0 - operatorConfidence(m);
  return wrong * wrong;
}

double operatorLogLikelihoodRatio(const Measurement& m) {
  const double c = operatorConfidence(m);
  const double logit = std::log(c) - std::log1p(-c);
  return operatorSaysTarget(m) ? logit : -logit;
}

bool NoGoCells::add(const std::vector<int>& cells) {
  std::vector<int> sorted = cells;
  std::sort(sorted.begin(), sorted.end());
  std::vector<int> merged;
  std::set_union(cells_.begin(), cells_.end(), sorted.begin(), sorted.end(), std::back_inserter(merged));
  merged.erase(std::unique(merged.begin(), merged.end()), merged.end());
  if (merged == cells_) return false;
  cells_ = std::move(merged);
  return true;
}

bool NoGoCells::clear(const std::vector<int>& cells) {
  const size_t before = cells_.size();
  if (cells.empty()) {
    cells_.clear();
  } else {
    cells_.erase(std::remove_if(cells_.begin(), cells_.end(),
                                [&](int c) { return std::find(cells.begin(), cells.end(), c) != cells.end(); }),
                 cells_.end());
  }
  return cells_.size() != before;
}

std::vector<int> NoGoCells::unionWith(const std::vector<int>& other) const {
  std::vector<int> all = other;
  all.insert(all.end(), cells_.begin(), cells_.end());
  std::sort(all.begin(), all.end());
  all.erase(std::unique(all.begin(), all.end()), all.end());
  return all;
}

}  // namespace unik
