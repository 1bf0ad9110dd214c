#pragma once
// One robot's belief: admission (validation + de-duplication) in front of a
// unik_core estimator, and per-robot counts. ROS-free; estimator_node and
// the planner's replica wrap it.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "unik_search/core/action.hpp"
#include "unik_search/core/declaration.hpp"
#include "unik_search/core/estimator.hpp"
#include "unik_search/core/robot_planner.hpp"
#include "unik_search/core/measurement_ledger.hpp"
#include "unik_search/core/search_method.hpp"

namespace unik {

// A posterior as the nodes exchange it (a snapshot of one BeliefTracker; the
// ROS layer converts it to unik_search/Belief).
struct BeliefState {
  int robot_id = -1;  // -1: an observer of the whole team
  std::string method;
  GridGeometry grid;
  Eigen::VectorXd mean;
  Eigen::VectorXd variance;
  std::vector<int> support;                      // sorted cell indices
  std::vector<uint32_t> measurements_per_robot;  // per robot id
  // The stopping rule on this belief (DeclarationRule): P(done) now (NaN: the
  // method cannot say), whether it declared the search complete, and the
  // measurements it had integrated when it did (0 before).
  double probability_done = 0.0;
  bool declared = false;
  uint32_t measurements_at_declaration = 0;
  uint32_t measurementsIntegrated() const;
  uint32_t robotsHeard() const;
};

class BeliefTracker {
 public:
  // robot_id -1: an observer. The row limit of validation is the largest
  // field of view of `fov` on `grid`.
  BeliefTracker(int robot_id, int team_size, const GridGeometry& grid,
                const FovParams& fov, const InferenceParams& inference);
  // Applies the stopping rule after every accepted measurement from now on
  // (a robot's estimator does; planner replicas and observers need not).
  // Throws std::invalid_argument when params are invalid.
  void applyDeclarationRule(const DeclarationParams& params);

  // Validates and de-duplicates; integrates exactly when accepted.
  Admission offer(const Measurement& m, uint64_t boot_epoch);

  // Readies the belief for `planner`'s decisions (RobotPlanner::attach);
  // before the first offer.
  void attachPlanner(const RobotPlanner& planner) { planner.attach(*estimator_); }

  BeliefState state() const;
  const Estimator& estimator() const { return *estimator_; }
  InferenceMethod method() const { return method_; }
  const MeasurementLedger& ledger() const { return ledger_; }
  const std::vector<uint32_t>& measurementsPerRobot() const { return per_robot_; }
  uint32_t integrated() const { return static_cast<uint32_t>(ledger_.accepted()); }
  // The stopping rule's verdict (false without applyDeclarationRule) and the
  // measurements integrated when it declared (0 before).
  bool declared() const { return declaration_ && declaration_->declared(); }
  uint32_t measurementsAtDeclaration() const { return measurements_at_declaration_; }
  // True when, for every robot id r < required.size(), at least required[r]
  // of r's measurements are integrated.
  bool holds(const std::vector<uint32_t>& required) const;
  // The first robot whose requirement is not met, or -1.
  int firstMissing(const std::vector<uint32_t>& required) const;

 private:
  int robot_id_;
  GridGeometry grid_;
  InferenceMethod method_;
  std::unique_ptr<Estimator> estimator_;
  MeasurementLedger ledger_;
  std::vector<uint32_t> per_robot_;
  std::optional<DeclarationRule> declaration_;
  uint32_t measurements_at_declaration_ = 0;
};

}  // namespace unik
