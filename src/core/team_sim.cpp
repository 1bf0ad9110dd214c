#include "unik_search/core/team_sim.hpp"

#include <cmath>
#include <queue>
#include <stdexcept>

namespace unik {

std::string TeamParams::validate() const {
  if (agents < 1 || agents > 1024) return "agents must be in [1, 1024]";
  if (!(comm_loss >= 0.0 && comm_loss <= 1.0)) return "comm loss must be in [0, 1]";
  if (!(comm_delay >= 0.0) || !std::isfinite(comm_delay)) return "comm delay must be >= 0";
  if (!(duration_min > 0.0) || !(duration_max >= duration_min) || !std::isfinite(duration_max)) {
    return "action durations need 0 < min <= max";
  }
  if (max_measurements < 1) return "max measurements must be >= 1";
  return DeclarationParams{declare_delta, declare_persist}.validate();
}

int TrialTrace::firstRecovery() const {
  for (size_t t = 0; t < recovered.size(); ++t) {
    if (recovered[t]) return static_cast<int>(t + 1);
  }
  return -1;
}

int TrialTrace::heldRecovery() const {
  if (!heldRecoveryKnown()) throw std::logic_error("held recovery of a trial that stopped before its budget");
  int t = static_cast<int>(recovered.size());
  if (t == 0 || !recovered[t - 1]) return -1;
  while (t > 1 && recovered[t - 2]) --t;
  return t;
}

const char* toString(AgentVisibility visibility) {
  return visibility == AgentVisibility::kExact ? "exact" : "blind";
}

bool parseAgentVisibility(const std::string& text, AgentVisibility* out) {
  if (text == "exact") {
    *out = AgentVisibility::kExact;
  } else if (text == "blind") {
    *out = AgentVisibility::kBlind;
  } else {
    return false;
  }
  return true;
}

namespace {

// A measurement as the agents receive it: blind agents are not told what the
// sensor could not see.
Measurement toldAgents(Measurement m, const TrialOcclusion& occlusion) {
  if (occlusion.agents == AgentVisibility::kBlind) m.visibility.clear();
  return m;
}

}  // namespace

std::vector<TrialTrace> runRandomPolicyTrial(const World& world, const SensorModel& sensor_model,
                                             const std::vector<InferenceMethod>& methods,
                                             const MethodParams& params, const TeamParams& team,
                                             uint64_t seed, const TrialOcclusion& occlusion) {
  const ActionSet actions(world.grid, sensor_model.fov);
  const SimulatedSensor sensor(world, sensor_model, occlusion.occluders);
  Rng rng(seed);
  std::vector<std::unique_ptr<Estimator>> estimators;
  std::vector<TrialTrace> traces(methods.size());
  std::vector<DeclarationRule> rules(methods.size(), DeclarationRule(team.declare_delta, team.declare_persist));
  for (size_t i = 0; i < methods.size(); ++i) {
    estimators.push_back(makeEstimator(methods[i], world.grid, params));
    traces[i].method = methods[i];
    traces[i].policy = Policy::kRandom;
    traces[i].budget = team.max_measurements;
    traces[i].measurements_per_agent.assign(team.agents, 0);
  }
  std::vector<uint64_t> sequence(team.agents, 0);
  for (int t = 0; t < team.max_measurements; ++t) {
    const int agent = t % team.agents;
    const Measurement m = toldAgents(sensor.sense(randomAction(actions, rng), agent, sequence[agent]++, rng), occlusion);
    bool all_recovered = true;
    for (size_t i = 0; i < methods.size(); ++i) {
      estimators[i]->integrate(m);
      const bool ok = fullRecovery(*estimators[i], world.targets);
      traces[i].recovered.push_back(ok);
      traces[i].measurements_per_agent[agent]++;
      // Every agent would hold this one belief: one check for the team.
      if (traces[i].declared_at < 0 && rules[i].check(*estimators[i])) {
        traces[i].declared_at = t + 1;
        traces[i].declaring_agent = agent;
      }
      all_recovered = all_recovered && ok;
    }
    if (team.stop_at_recovery && all_recovered) break;
  }
  return traces;
}

namespace {

struct Event {
  double time = 0.0;
  int kind = 0;     // 0: delivery (before decisions at the same time), 1: action done
  uint64_t order = 0;  // insertion counter, makes the queue order total
  int agent = 0;
  int message = -1;  // index into the sent measurements, for deliveries
  bool operator>(const Event& o) const {
    if (time != o.time) return time > o.time;
    if (kind != o.kind) return kind > o.kind;
    return order > o.order;
  }
};

struct Agent {
  std::unique_ptr<Estimator> estimator;
  Rng rng{0};
  int cell = 0;
  SensingAction pending;
  uint64_t sequence = 0;
};

}  // namespace

TrialTrace runThompsonTrial(const World& world, const SensorModel& sensor_model,
                            InferenceMethod method, const MethodParams& params,
                            const TeamParams& team, uint64_t seed, const TrialOcclusion& occlusion) {
  const std::string error = team.validate();
  if (!error.empty()) throw std::invalid_argument(error);
  // The planners predict with the agents' field of view; the sensor senses with the true one.
  const ActionSet actions(world.grid, params.fov);
  const SimulatedSensor sensor(world, sensor_model, occlusion.occluders);
  // Only the method's own planner: TS-UnIK's band alone is O(M Q^2).
  const std::unique_ptr<Planner> planner = makePlanner(method, Policy::kThompson, actions, params);
  Rng sensor_rng(deriveSeed(seed, 1));
  Rng comm_rng(deriveSeed(seed, 2));

  TrialTrace trace;
  trace.method = method;
  trace.policy = Policy::kThompson;
  trace.budget = team.max_measurements;
  trace.measurements_per_agent.assign(team.agents, 0);
  std::unique_ptr<Estimator> evaluator = makeEstimator(method, world.grid, params);

  std::vector<Agent> agents(team.agents);
  std::vector<DeclarationRule> rules(team.agents, DeclarationRule(team.declare_delta, team.declare_persist));
  // The first agent whose own belief declares, after each integration (its
  // own measurement or a teammate's), at the team's count of measurements.
  auto checkDeclaration = [&](int j, int taken_so_far) {
    if (trace.declared_at < 0 && rules[j].check(*agents[j].estimator)) {
      trace.declared_at = taken_so_far;
      trace.declaring_agent = j;
    }
  };
  auto decide = [&](Agent& agent) {
    agent.pending = planner->decide(*agent.estimator, agent.cell, agent.rng).action;
  };
  auto duration = [&](Agent& agent) {
    return team.duration_min + (team.duration_max - team.duration_min) * agent.rng.uniform();
  };

  std::priority_queue<Event, std::vector<Event>, std::greater<Event>> queue;
  uint64_t order = 0;
  for (int j = 0; j < team.agents; ++j) {
    Agent& agent = agents[j];
    agent.estimator = makeEstimator(method, world.grid, params);
    planner->attach(*agent.estimator);  // large grids: the band of P^2 that TS-UnIK reads
    agent.rng = Rng(deriveSeed(seed, 3, static_cast<uint64_t>(j)));
    agent.cell = static_cast<int>(agent.rng.uniformInt(world.grid.cellCount()));
    decide(agent);
    queue.push({duration(agent), 1, order++, j, -1});
  }

  std::vector<Measurement> sent;
  int taken = 0;
  while (taken < team.max_measurements && !queue.empty()) {
    const Event event = queue.top();
    queue.pop();
    if (event.kind == 0) {
      agents[event.agent].estimator->integrate(sent[event.message]);
      checkDeclaration(event.agent, taken);
      continue;
    }
    Agent& agent = agents[event.agent];
    Measurement m = toldAgents(sensor.sense(agent.pending, event.agent, agent.sequence++, sensor_rng), occlusion);
    ++taken;
    trace.measurements_per_agent[event.agent]++;
    agent.estimator->integrate(m);
    checkDeclaration(event.agent, taken);
    evaluator->integrate(m);
    const bool recovered = fullRecovery(*evaluator, world.targets);
    trace.recovered.push_back(recovered);
    if (team.stop_at_recovery && recovered) break;
    const int message = static_cast<int>(sent.size());
    sent.push_back(std::move(m));
    for (int k = 0; k < team.agents; ++k) {
      if (k == event.agent) continue;
      if (team.comm_loss > 0.0 && comm_rng.uniform() < team.comm_loss) continue;
      if (team.comm_delay <= 0.0) {
        agents[k].estimator->integrate(sent[message]);
        checkDeclaration(k, taken);
      } else {
        queue.push({event.time + team.comm_delay, 0, order++, k, message});
      }
    }
    agent.cell = agent.pending.cell;
    decide(agent);
    queue.push({event.time + duration(agent), 1, order++, event.agent, -1});
  }
  for (const Agent& agent : agents) trace.integrated_per_agent.push_back(agent.estimator->measurementsIntegrated());
  return trace;
}

}  // namespace unik
