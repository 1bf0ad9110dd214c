#pragma once
// Decentralized, asynchronous team simulation (paper Section II
// Communication, Section V-B): J agents, each with its own measurement set,
// posterior and planner; no coordinator, no barrier. Agents finish actions at
// random times and plan from whatever they have received.
#include <string>
#include <vector>

#include "unik_search/core/nats.hpp"
#include "unik_search/core/occupancy_planner.hpp"
#include "unik_search/core/planner.hpp"
#include "unik_search/core/sensor.hpp"
#include "unik_search/core/unik.hpp"

namespace unik {

enum class Policy { kRandom, kThompson };

// From this many cells on, TS-UnIK agents keep the band of P^2 current at
// each update (UnikFilter::maintainSquaredBand): forming it per decision then
// costs more than maintaining it.
constexpr int kSquaredBandMinCells = 2048;
enum class InferenceMethod { kUnik, kNats, kLu, kOccupancy };
// Every inference method, in the order figures list them (a new method is one
// more entry here).
const std::vector<InferenceMethod>& allInferenceMethods();
const char* toString(Policy policy);
const char* toString(InferenceMethod method);
bool parsePolicy(const std::string& text, Policy* out);
bool parseInferenceMethod(const std::string& text, InferenceMethod* out);

// Everything an agent's inference and planning need.
struct MethodParams {
  UnikParams unik;
  NatsParams nats;
  TsUnikParams ts_unik;
  NatsTsParams nats_ts;
  OccupancyParams occupancy;
  OccupancyTsParams occupancy_ts;
  // The field of view the agents' planners predict with (the rows of a
  // measurement are always the cells the true sensor saw).
  FovParams fov;
  std::string validate() const;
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

std::unique_ptr<Estimator> makeEstimator(InferenceMethod method, const GridGeometry& grid,
                                         const MethodParams& params);

struct TeamParams {
  int agents = 1;
  double comm_loss = 0.0;     // probability that one send to one teammate is lost
  double comm_delay = 0.0;    // [mean action durations] delivery delay of a send
  double duration_min = 0.5;  // [mean action durations] action duration ~ U[min, max]
  double duration_max = 1.5;
  int max_measurements = 500;  // T, the team's total
  bool stop_at_recovery = false;
  std::string validate() const;
};

// Full-recovery status of the team after each measurement. "The team" is an
// evaluator that receives every measurement the team takes, in the order
// taken (with comm_loss 0 and no delay, every agent's own belief equals it up
// to the order of updates).
struct TrialTrace {
  InferenceMethod method = InferenceMethod::kUnik;
  Policy policy = Policy::kRandom;
  std::vector<unsigned char> recovered;  // [t-1]: full recovery after t measurements
  std::vector<int> measurements_per_agent;
  // Measurements each agent's own estimator had integrated at the end, own
  // and received (Thompson trials only).
  std::vector<int> integrated_per_agent;
  int firstRecovery() const;  // measurements at first full recovery, -1 if never
};

// Random policy: one stream of actions and observations; every method in
// `methods` integrates exactly the same measurements (the paper's paired
// comparison). Agent identities only label measurements.
std::vector<TrialTrace> runRandomPolicyTrial(const World& world, const SensorModel& sensor,
                                             const std::vector<InferenceMethod>& methods,
                                             const MethodParams& params, const TeamParams& team,
                                             uint64_t seed);

// Thompson sampling: TS-UnIK for kUnik / kLu, NATS-TS for kNats, the
// occupancy planner for kOccupancy; each agent owns an estimator and a planner.
TrialTrace runThompsonTrial(const World& world, const SensorModel& sensor, InferenceMethod method,
                            const MethodParams& params, const TeamParams& team, uint64_t seed);

}  // namespace unik
