#pragma once
// The method registry: which inference methods and policies exist, what
// each needs (MethodParams), its estimator (makeEstimator) and the planner
// that decides over its belief (makePlanner, behind the Planner interface).
// unik_sim's team simulation, the in-process lockstep team and the ROS
// planner node all dispatch here and nowhere else (docs/architecture.md,
// "Adding a method").
#include <memory>
#include <string>
#include <vector>

#include "unik_search/core/action.hpp"
#include "unik_search/core/calibrated_occupancy.hpp"
#include "unik_search/core/estimator.hpp"
#include "unik_search/core/exact_posterior.hpp"
#include "unik_search/core/nats.hpp"
#include "unik_search/core/occupancy.hpp"
#include "unik_search/core/occupancy_planner.hpp"
#include "unik_search/core/planner.hpp"
#include "unik_search/core/rng.hpp"
#include "unik_search/core/sensor.hpp"
#include "unik_search/core/unik.hpp"

namespace unik {

enum class Policy { kRandom, kThompson };
// kRobust: the occupancy filter with a robust row likelihood (clutter and a
// miss floor, MethodParams::robust) and its planner. kExact: the exact
// posterior over target sets (small problems, random actions only).
// kCalibrated: the robust filter estimating its sensor per robot as it
// searches (MethodParams::calibration; docs/occupancy.md, "Self-calibration").
enum class InferenceMethod { kUnik, kNats, kLu, kOccupancy, kRobust, kCalibrated, kExact };

// Every inference method, in the order figures list them.
const std::vector<InferenceMethod>& allInferenceMethods();
// The methods with a Thompson planner, which robots can run (all but exact,
// the exact posterior: a yardstick for small problems under random actions).
const std::vector<InferenceMethod>& thompsonInferenceMethods();
bool hasThompsonPlanner(InferenceMethod method);
const char* toString(Policy policy);
const char* toString(InferenceMethod method);
bool parsePolicy(const std::string& text, Policy* out);
// The robots' default method (config/robot/default.yaml says the same, a test
// checks it): why this one, docs/results.md "The robots' default method".
constexpr InferenceMethod kDefaultInferenceMethod = InferenceMethod::kOccupancy;
// A method's name, or "default" for kDefaultInferenceMethod.
bool parseInferenceMethod(const std::string& text, InferenceMethod* out);
// "unik, nats, lu, occupancy, robust, calibrated, exact": for help texts and error messages.
std::string inferenceMethodNames();

// From this many cells on, a TS-UnIK belief keeps the band of P^2 current at
// each update (UnikFilter::maintainSquaredBand): forming it per decision then
// costs more than maintaining it. makePlanner attaches it.
constexpr int kSquaredBandMinCells = 2048;
// From this many cells on, UnIK and LU keep P = A A^T (keep_square_root) so
// each Thompson sample costs O(M^2), not an O(M^3) factorization (it doubles
// the memory per belief). unik_sim and the ROS nodes both default to it.
constexpr int kSquareRootMinCells = 2048;
bool keepSquareRootByDefault(const GridGeometry& grid);

// The robust method's default clutter share of empty rows and miss floor of
// targets (rosparams inference/robust/false_alarm and inference/robust/miss).
constexpr double kRobustFalseAlarm = 0.1;
constexpr double kRobustMiss = 0.05;

// Everything an agent's inference and planning need.
struct MethodParams {
  UnikParams unik;
  NatsParams nats;
  OccupancyParams occupancy;
  // The exact posterior's own options; its prior, sensor model and support
  // rule are the occupancy filter's (`occupancy` above).
  ExactPosteriorParams exact;
  // The robust method: `occupancy` (prior, sensor model, support rule) with
  // this robustness (occupancy's own stays off). Defaults: docs/occupancy.md,
  // "The robust filter" (how they were chosen).
  RowRobustness robust{kRobustFalseAlarm, kRobustMiss};
  // The calibrated method: the robust filter (`occupancy` with `robust`,
  // whose e_fa is the prior clutter share) re-estimating its sensor thus.
  SelfCalibrationParams calibration;
  // The options every planner shares (travel penalty, reach, excluded
  // cells): one copy, handed to whichever planner the method uses.
  PlanningParams planning;
  // Each planner's own options; makePlanner fills their `planning` from the
  // one above, whatever they hold.
  TsUnikParams ts_unik;
  NatsTsParams nats_ts;
  OccupancyTsParams occupancy_ts;
  // The field of view the agents' planners predict with (the rows of a
  // measurement are always the cells the true sensor saw).
  FovParams fov;
  std::string validate() const;
};

// What an estimator and its planner run: the method and its parameters.
struct InferenceParams {
  // The robots' default (config/robot/default.yaml): fewest measurements under the camera.
  InferenceMethod method = kDefaultInferenceMethod;
  MethodParams params;
};

// `base` with everything the agents know of their sensor set from
// `agent_sensor`: the field of view, UnIK's location field (+-r_u along the
// line of sight) and swap r_u, and the detection noise of every filter.
// UnIK, LU and NATS keep one Gaussian variance per row and must choose it
// before knowing the row's label: they use the targets' sigma^2(l) on every
// row (a low reading on a target is a miss, and modelling it with the empty
// cells' much smaller variance would make one miss erase a target; see
// docs/sensor_model.md). LU's constant variance is its own parameter. A
// filter with a per-label likelihood takes both models here.
MethodParams methodParamsForSensor(const SensorModel& agent_sensor, MethodParams base = {});
// What the robust method's filter and planner run: params.occupancy with
// params.robust as its robustness.
OccupancyParams robustOccupancyParams(const MethodParams& params);

std::unique_ptr<Estimator> makeEstimator(InferenceMethod method, const GridGeometry& grid,
                                         const MethodParams& params);

// Action selection over one method's belief (cf. nav_core's
// BaseGlobalPlanner: move_base holds one behind this kind of interface).
class Planner {
 public:
  virtual ~Planner() = default;
  // The next action for a robot standing in current_cell. `belief` must be
  // of the method the planner was made for: another throws
  // std::invalid_argument naming both. Throws std::runtime_error when every
  // feasible action stands in an excluded cell.
  virtual Decision decide(const Estimator& belief, int current_cell, Rng& rng) const = 0;
  // Cells no action may stand in from now on (true entries; see
  // PlanningParams::excluded_cells). Empty: none.
  virtual void setExcludedCells(std::vector<bool> excluded) = 0;
  // Readies a belief for this planner's decisions: checks its method and,
  // for TS-UnIK on grids of kSquaredBandMinCells cells or more, makes it
  // maintain the band of P^2 the decisions read. Call it once per belief
  // before its first measurement (a belief made later, e.g. a planner's
  // replica after a restart, is attached again).
  virtual void attach(Estimator& belief) const = 0;
  virtual const char* name() const = 0;  // "TS-UnIK", "NATS-TS", "TS-occupancy" or "random"
};

// The planner of `policy` over `method`'s belief: TS-UnIK for unik and lu,
// NATS-TS for nats, the occupancy Thompson planner for occupancy, robust and
// calibrated (over the robust likelihood for robust and calibrated: the
// calibrated planner predicts with the calibration's sensor, not the
// current estimate); uniformly
// random actions for Policy::kRandom whatever the method. The exact
// posterior has only the random planner: Thompson throws std::invalid_argument
// (the occupancy planner reads the filter's log-odds and its gain table, not
// a posterior over configurations). `actions` must
// outlive the planner. The second form also attaches `belief`.
std::unique_ptr<Planner> makePlanner(InferenceMethod method, Policy policy, const ActionSet& actions,
                                     const MethodParams& params);
std::unique_ptr<Planner> makePlanner(InferenceMethod method, Policy policy, const ActionSet& actions,
                                     const MethodParams& params, Estimator& belief);

}  // namespace unik
