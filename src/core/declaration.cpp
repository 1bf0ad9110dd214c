#include "unik_search/core/declaration.hpp"

#include <utility>

namespace unik {

std::string DeclarationParams::validate() const {
  if (!(delta > 0.0 && delta < 0.5)) return "declare delta must be in (0, 0.5)";
  if (persist < 1) return "declare persist must be >= 1";
  return {};
}

bool declaresDone(const Estimator& estimator, double declare_delta) {
  return estimator.probabilityDone() >= 1.0 - declare_delta;  // false for NaN
}

bool DeclarationRule::check(const Estimator& estimator) {
  if (declared_) return true;
  if (!declaresDone(estimator, delta_)) {
    streak_ = 0;
    return false;
  }
  std::vector<int> support = estimator.support();
  streak_ = streak_ > 0 && support == streak_support_ ? streak_ + 1 : 1;
  streak_support_ = std::move(support);
  declared_ = streak_ >= persist_;
  return declared_;
}

}  // namespace unik
