#pragma once
// One robot's belief: admission (validation + de-duplication) in front of a
// unik_core estimator, and per-robot counts. ROS-free; estimator_node and
// the planner's replica wrap it.
#include <cstdint>
#include <memory>
#include <vector>

#include "unik_search/core/action.hpp"
#include "unik_search/core/estimator.hpp"
#include "unik_search/core/robot_planner.hpp"
#include "unik_search/ros/conversions.hpp"
#include "unik_search/ros/measurement_ledger.hpp"
#include "unik_search/ros/params.hpp"

namespace unik_ros {

class BeliefTracker {
 public:
  // robot_id -1: an observer. The row limit of validation is the largest
  // field of view of `fov` on `grid`.
  BeliefTracker(int robot_id, int team_size, const unik::GridGeometry& grid,
                const unik::FovParams& fov, const InferenceParams& inference);

  // Validates and de-duplicates; integrates exactly when accepted.
  Admission offer(const unik::Measurement& m, uint64_t boot_epoch);

  // Readies the belief for `planner`'s decisions (RobotPlanner::attach);
  // before the first offer.
  void attachPlanner(const unik::RobotPlanner& planner) { planner.attach(*estimator_); }

  BeliefState state() const;
  const unik::Estimator& estimator() const { return *estimator_; }
  unik::InferenceMethod method() const { return method_; }
  const MeasurementLedger& ledger() const { return ledger_; }
  const std::vector<uint32_t>& measurementsPerRobot() const { return per_robot_; }
  uint32_t integrated() const { return static_cast<uint32_t>(ledger_.accepted()); }
  // True when, for every robot id r < required.size(), at least required[r]
  // of r's measurements are integrated.
  bool holds(const std::vector<uint32_t>& required) const;
  // The first robot whose requirement is not met, or -1.
  int firstMissing(const std::vector<uint32_t>& required) const;

 private:
  int robot_id_;
  unik::GridGeometry grid_;
  unik::InferenceMethod method_;
  std::unique_ptr<unik::Estimator> estimator_;
  MeasurementLedger ledger_;
  std::vector<uint32_t> per_robot_;
};

}  // namespace unik_ros
