#include "unik_search/core/search_method.hpp"

#include <stdexcept>

namespace unik {

namespace {

struct MethodEntry {
  InferenceMethod method;
  const char* name;
  bool thompson;  // has a Thompson planner (robots can run it)
};
// The registry, in the order figures list the methods.
constexpr MethodEntry kMethods[] = {
    {InferenceMethod::kUnik, "unik", true},
    {InferenceMethod::kNats, "nats", true},
    {InferenceMethod::kLu, "lu", true},
    {InferenceMethod::kOccupancy, "occupancy", true},
    {InferenceMethod::kRobust, "robust", true},
    {InferenceMethod::kCalibrated, "calibrated", true},
    {InferenceMethod::kExact, "exact", false},
};

}  // namespace

const std::vector<InferenceMethod>& allInferenceMethods() {
  static const std::vector<InferenceMethod> methods = [] {
    std::vector<InferenceMethod> all;
    for (const MethodEntry& entry : kMethods) all.push_back(entry.method);
    return all;
  }();
  return methods;
}

const std::vector<InferenceMethod>& thompsonInferenceMethods() {
  static const std::vector<InferenceMethod> methods = [] {
    std::vector<InferenceMethod> with_planner;
    for (const MethodEntry& entry : kMethods) {
      if (entry.thompson) with_planner.push_back(entry.method);
    }
    return with_planner;
  }();
  return methods;
}

bool hasThompsonPlanner(InferenceMethod method) {
  for (const MethodEntry& entry : kMethods) {
    if (entry.method == method) return entry.thompson;
  }
  return false;
}

const char* toString(Policy policy) { return policy == Policy::kRandom ? "random" : "ts"; }

const char* toString(InferenceMethod method) {
  for (const MethodEntry& entry : kMethods) {
    if (entry.method == method) return entry.name;
  }
  return "invalid";
}

bool parsePolicy(const std::string& text, Policy* out) {
  if (text == "random") {
    *out = Policy::kRandom;
  } else if (text == "ts") {
    *out = Policy::kThompson;
  } else {
    return false;
  }
  return true;
}

bool parseInferenceMethod(const std::string& text, InferenceMethod* out) {
  if (text == "default") {
    *out = kDefaultInferenceMethod;
    return true;
  }
  for (const MethodEntry& entry : kMethods) {
    if (text == entry.name) {
      *out = entry.method;
      return true;
    }
  }
  return false;
}

std::string inferenceMethodNames() {
  std::string names;
  for (const MethodEntry& entry : kMethods) {
    if (!names.empty()) names += ", ";
    names += entry.name;
  }
  return names;
}

bool keepSquareRootByDefault(const GridGeometry& grid) { return grid.cellCount() >= kSquareRootMinCells; }

std::string MethodParams::validate() const {
  for (const std::string& e : {unik.validate(), nats.validate(), planning.validate(), ts_unik.validate(),
                               occupancy.validate(), robust.validate(), calibration.validate(), exact.validate(), occupancy_ts.validate(),
                               fov.validate()}) {
    if (!e.empty()) return e;
  }
  return {};
}

MethodParams methodParamsForSensor(const SensorModel& agent_sensor, MethodParams base) {
  base.fov = agent_sensor.fov;
  base.unik.detection = agent_sensor.target_detection;
  base.unik.field_radial_cells = agent_sensor.location.radial_sigma_cells;
  base.unik.swap_radial_sigma_cells = agent_sensor.location.radial_sigma_cells;
  base.nats.detection = agent_sensor.target_detection;
  base.occupancy.target_detection = agent_sensor.target_detection;
  base.occupancy.empty_detection = agent_sensor.empty_detection;
  base.occupancy.location = agent_sensor.location;
  base.occupancy.report_threshold = agent_sensor.report_threshold;
  base.exact.noise_shape = agent_sensor.noise_shape;
  return base;
}

OccupancyParams robustOccupancyParams(const MethodParams& params) {
  OccupancyParams robust = params.occupancy;
  robust.robustness = params.robust;
  return robust;
}

std::unique_ptr<Estimator> makeEstimator(InferenceMethod method, const GridGeometry& grid,
                                         const MethodParams& params) {
  switch (method) {
    case InferenceMethod::kUnik: return std::make_unique<UnikFilter>(grid, params.unik, "unik");
    case InferenceMethod::kLu: return std::make_unique<UnikFilter>(grid, luParams(params.unik), "lu");
    case InferenceMethod::kNats: return std::make_unique<NatsEstimator>(grid, params.nats);
    case InferenceMethod::kOccupancy: return std::make_unique<OccupancyFilter>(grid, params.occupancy);
    case InferenceMethod::kRobust:
      return std::make_unique<OccupancyFilter>(grid, robustOccupancyParams(params), "robust");
    case InferenceMethod::kCalibrated:
      return std::make_unique<CalibratedOccupancyFilter>(grid, robustOccupancyParams(params), params.calibration);
    case InferenceMethod::kExact: return std::make_unique<ExactPosterior>(grid, params.occupancy, params.exact);
  }
  throw std::invalid_argument("unknown inference method");
}

namespace {

// The one type check between a planner and the belief it is handed.
template <class Belief>
const Belief& beliefOf(const Estimator& belief, const char* planner, const char* wanted) {
  const auto* typed = dynamic_cast<const Belief*>(&belief);
  if (typed == nullptr) {
    throw std::invalid_argument(std::string(planner) + " decides over a " + wanted + " belief, not over '" +
                                belief.name() + "'");
  }
  return *typed;
}

// What each concrete planner brings to the Planner interface: the belief
// type it decides over (checked once, in beliefOf) and how a belief is
// readied for it.
struct TsUnikTraits {
  using Concrete = TsUnikPlanner;
  using Belief = UnikFilter;
  static constexpr const char* kName = "TS-UnIK";
  static constexpr const char* kBelief = "UnIK or LU";
  // Large grids: the band of P^2 the decisions read, kept by the filter.
  static void ready(const TsUnikPlanner& planner, const ActionSet& actions, UnikFilter& belief) {
    if (actions.grid().cellCount() >= kSquaredBandMinCells) belief.maintainSquaredBand(planner.band());
  }
};
struct NatsTsTraits {
  using Concrete = NatsTsPlanner;
  using Belief = NatsEstimator;
  static constexpr const char* kName = "NATS-TS";
  static constexpr const char* kBelief = "NATS";
  static void ready(const NatsTsPlanner&, const ActionSet&, NatsEstimator&) {}
};
struct OccupancyTsTraits {
  using Concrete = OccupancyThompsonPlanner;
  using Belief = OccupancyFilter;
  static constexpr const char* kName = "TS-occupancy";
  static constexpr const char* kBelief = "occupancy, robust or calibrated";
  static void ready(const OccupancyThompsonPlanner&, const ActionSet&, OccupancyFilter&) {}
};

template <class Traits>
class MethodPlanner final : public Planner {
 public:
  template <class... Args>
  explicit MethodPlanner(const ActionSet& actions, const Args&... args)
      : planner_(actions, args...), actions_(actions) {}
  Decision decide(const Estimator& belief, int current_cell, Rng& rng) const override {
    return planner_.decide(beliefOf<typename Traits::Belief>(belief, Traits::kName, Traits::kBelief), current_cell,
                           rng);
  }
  void setExcludedCells(std::vector<bool> excluded) override { planner_.setExcludedCells(std::move(excluded)); }
  void attach(Estimator& belief) const override {
    beliefOf<typename Traits::Belief>(belief, Traits::kName, Traits::kBelief);
    Traits::ready(planner_, actions_, static_cast<typename Traits::Belief&>(belief));
  }
  const char* name() const override { return Traits::kName; }

 private:
  typename Traits::Concrete planner_;
  const ActionSet& actions_;
};

// Uniformly random feasible actions; any belief will do.
class RandomPlanner final : public Planner {
 public:
  RandomPlanner(const ActionSet& actions, PlanningParams params) : actions_(actions), params_(std::move(params)) {}
  Decision decide(const Estimator&, int, Rng& rng) const override {
    Decision decision;
    decision.action = randomAction(actions_, params_, rng);
    decision.candidates = static_cast<int>(actions_.feasibleIds().size());
    return decision;
  }
  void setExcludedCells(std::vector<bool> excluded) override { params_.excluded_cells = std::move(excluded); }
  void attach(Estimator&) const override {}
  const char* name() const override { return "random"; }

 private:
  const ActionSet& actions_;
  PlanningParams params_;
};

}  // namespace

std::unique_ptr<Planner> makePlanner(InferenceMethod method, Policy policy, const ActionSet& actions,
                                     const MethodParams& params) {
  if (policy == Policy::kRandom) return std::make_unique<RandomPlanner>(actions, params.planning);
  switch (method) {
    case InferenceMethod::kUnik:
    case InferenceMethod::kLu: {
      TsUnikParams ts = params.ts_unik;
      ts.planning = params.planning;
      return std::make_unique<MethodPlanner<TsUnikTraits>>(actions, ts);
    }
    case InferenceMethod::kNats: {
      NatsTsParams ts = params.nats_ts;
      ts.planning = params.planning;
      return std::make_unique<MethodPlanner<NatsTsTraits>>(actions, ts);
    }
    case InferenceMethod::kOccupancy:
    case InferenceMethod::kRobust:
    case InferenceMethod::kCalibrated: {
      OccupancyTsParams ts = params.occupancy_ts;
      ts.planning = params.planning;
      const OccupancyParams model =
          method == InferenceMethod::kOccupancy ? params.occupancy : robustOccupancyParams(params);
      return std::make_unique<MethodPlanner<OccupancyTsTraits>>(actions, model, ts);
    }
    case InferenceMethod::kExact:
      throw std::invalid_argument("the exact posterior has no Thompson planner: run it with --policy random");
  }
  throw std::invalid_argument("unknown inference method");
}

std::unique_ptr<Planner> makePlanner(InferenceMethod method, Policy policy, const ActionSet& actions,
                                     const MethodParams& params, Estimator& belief) {
  std::unique_ptr<Planner> planner = makePlanner(method, policy, actions, params);
  planner->attach(belief);
  return planner;
}

}  // namespace unik
