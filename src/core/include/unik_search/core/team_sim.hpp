#pragma once
// Decentralized, asynchronous team simulation (paper Section II
// Communication, Section V-B): J agents, each with its own measurement set,
// posterior and planner; no coordinator, no barrier. Agents finish actions at
// random times and plan from whatever they have received.
#include <memory>
#include <string>
#include <vector>

#include "unik_search/core/declaration.hpp"
#include "unik_search/core/search_method.hpp"
#include "unik_search/core/sensor.hpp"
#include "unik_search/core/world.hpp"

namespace unik {

struct TeamParams {
  int agents = 1;
  double comm_loss = 0.0;     // probability that one send to one teammate is lost
  double comm_delay = 0.0;    // [mean action durations] delivery delay of a send
  double duration_min = 0.5;  // [mean action durations] action duration ~ U[min, max]
  double duration_max = 1.5;
  int max_measurements = 500;  // T, the team's total
  bool stop_at_recovery = false;
  // The stopping rule: the team declares the search done the first time one
  // agent's belief gives P(done) >= 1 - declare_delta
  // (Estimator::probabilityDone). In (0, 0.5).
  double declare_delta = 0.05;
  // A more conservative rule: the agent declares only once its belief has
  // met the threshold at declare_persist consecutive checks (integrations)
  // with the same reported set. 1: the first time (the rule above).
  int declare_persist = 1;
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
  // T the trial ran under (TeamParams::max_measurements); 0: not stated.
  int budget = 0;
  std::vector<int> measurements_per_agent;
  // Measurements each agent's own estimator had integrated at the end, own
  // and received (Thompson trials only).
  std::vector<int> integrated_per_agent;
  int firstRecovery() const;  // measurements at first full recovery, -1 if never
  // Held recovery: the measurement from which full recovery never drops
  // again up to the budget T (the first t with recovered after every t' in
  // [t, T]); -1 when not recovered at T. Known only for a trial that ran to
  // its budget: one that stopped at recovery (stop_at_recovery) cannot tell
  // whether recovery would have held.
  bool heldRecoveryKnown() const { return budget > 0 && static_cast<int>(recovered.size()) == budget; }
  int heldRecovery() const;  // requires heldRecoveryKnown()
  // The team's declaration: measurements the team had taken when an agent
  // first had P(done) >= 1 - delta; -1 when none did in the measurements
  // run. Known when it declared or the trial ran to its budget.
  int declared_at = -1;
  int declaring_agent = -1;
  bool declarationKnown() const { return declared_at > 0 || heldRecoveryKnown(); }
};

// What the agents' filters are told of each row's visibility in a world
// with occluders (unik_sim --agent-visibility): the sensor's own share
// (kExact), or nothing, every row read as fully seen (kBlind, the filters of
// before), on the same measurements.
enum class AgentVisibility { kExact, kBlind };
const char* toString(AgentVisibility visibility);
bool parseAgentVisibility(const std::string& text, AgentVisibility* out);

// The occluders of a trial's world and what the agents are told of them.
struct TrialOcclusion {
  std::shared_ptr<const Occluders> occluders;  // none: an open field, every row fully seen
  AgentVisibility agents = AgentVisibility::kExact;
};

// Random policy: one stream of actions and observations; every method in
// `methods` integrates exactly the same measurements (the paper's paired
// comparison). Agent identities only label measurements.
std::vector<TrialTrace> runRandomPolicyTrial(const World& world, const SensorModel& sensor,
                                             const std::vector<InferenceMethod>& methods,
                                             const MethodParams& params, const TeamParams& team,
                                             uint64_t seed, const TrialOcclusion& occlusion = {});

// Thompson sampling: each agent owns an estimator; one planner of the method
// (makePlanner: TS-UnIK for kUnik / kLu, NATS-TS for kNats, the occupancy
// planner for kOccupancy) decides for all of them, each with its own stream.
TrialTrace runThompsonTrial(const World& world, const SensorModel& sensor, InferenceMethod method,
                            const MethodParams& params, const TeamParams& team, uint64_t seed,
                            const TrialOcclusion& occlusion = {});

}  // namespace unik
