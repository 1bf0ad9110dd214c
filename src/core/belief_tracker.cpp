#include "unik_search/core/belief_tracker.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>

#include "unik_search/core/operator_observation.hpp"

namespace unik {

uint32_t BeliefState::measurementsIntegrated() const {
  return std::accumulate(measurements_per_robot.begin(), measurements_per_robot.end(), uint32_t{0});
}

uint32_t BeliefState::robotsHeard() const {
  return static_cast<uint32_t>(std::count_if(measurements_per_robot.begin(),
                                             measurements_per_robot.end(),
                                             [](uint32_t n) { return n > 0; }));
}

namespace {
int largestFov(const GridGeometry& grid, const FovParams& fov) {
  return ActionSet(grid, fov).maxFovSize();
}
}  // namespace

BeliefTracker::BeliefTracker(int robot_id, int team_size, const GridGeometry& grid,
                             const FovParams& fov, const InferenceParams& inference)
    : robot_id_(robot_id),
      grid_(grid),
      method_(inference.method),
      estimator_(makeEstimator(inference.method, grid, inference.params)),
      ledger_(grid, team_size, largestFov(grid, fov)),
      per_robot_(static_cast<size_t>(team_size), 0) {}

void BeliefTracker::applyDeclarationRule(const DeclarationParams& params) {
  const std::string error = params.validate();
  if (!error.empty()) throw std::invalid_argument(error);
  declaration_.emplace(params);
}

Admission BeliefTracker::offer(const Measurement& m, uint64_t boot_epoch) {
  Admission admission = ledger_.admit(m, boot_epoch);
  if (admission.verdict != Verdict::kAccepted) return admission;
  estimator_->integrate(m);
  // Counts what robots sensed (the lockstep's and executive's requirements):
  // an operator observation is not one.
  if (!isOperatorObservation(m)) ++per_robot_[static_cast<size_t>(m.agent_id)];
  if (declaration_ && !declaration_->declared() && declaration_->check(*estimator_)) {
    measurements_at_declaration_ = integrated();
  }
  return admission;
}

BeliefState BeliefTracker::state() const {
  BeliefState s;
  s.robot_id = robot_id_;
  s.method = toString(method_);
  s.grid = grid_;
  s.mean = estimator_->mean();
  s.variance = estimator_->varianceDiagonal();
  s.support = estimator_->support();
  s.measurements_per_robot = per_robot_;
  s.probability_done = estimator_->probabilityDone();
  s.declared = declared();
  s.measurements_at_declaration = measurements_at_declaration_;
  return s;
}

bool BeliefTracker::holds(const std::vector<uint32_t>& required) const {
  return firstMissing(required) < 0;
}

int BeliefTracker::firstMissing(const std::vector<uint32_t>& required) const {
  for (size_t r = 0; r < required.size(); ++r) {
    const uint32_t have = r < per_robot_.size() ? per_robot_[r] : 0;
    if (have < required[r]) return static_cast<int>(r);
  }
  return -1;
}

}  // namespace unik
