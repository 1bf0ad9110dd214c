#pragma once
// The stopping rule a robot applies to its own belief (docs/declaration.md):
// the search is declared complete when the belief gives P(done) >= 1 - delta
// (Estimator::probabilityDone: the reported targets are all the targets,
// and all real) at `persist` consecutive integrations with the same
// reported set. Deterministic from the measurements integrated, so every
// holder of the same measurements in the same order declares at the same one.
#include <string>
#include <vector>

#include "unik_search/core/estimator.hpp"

namespace unik {

struct DeclarationParams {
  double delta = 0.05;  // in (0, 0.5): the share of declarations allowed to be wrong
  int persist = 1;      // >= 1 consecutive integrations meeting the threshold
  // Empty when valid, else a message naming the bad field.
  std::string validate() const;
};

// Whether a belief declares the search done: P(done) >= 1 - delta (NaN, a
// method that cannot say, never declares).
bool declaresDone(const Estimator& estimator, double declare_delta);

// One robot's rule over time: declaresDone at `persist` consecutive checks
// with the same reported set; sticky once met.
class DeclarationRule {
 public:
  explicit DeclarationRule(const DeclarationParams& params) : delta_(params.delta), persist_(params.persist) {}
  DeclarationRule(double delta, int persist) : delta_(delta), persist_(persist) {}
  // Checks the belief after an integration; true once the rule is met (and from then on).
  bool check(const Estimator& estimator);
  bool declared() const { return declared_; }

 private:
  double delta_;
  int persist_;
  int streak_ = 0;
  bool declared_ = false;
  std::vector<int> streak_support_;
};

}  // namespace unik
