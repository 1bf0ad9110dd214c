// The method registry and the Planner interface: every method's name round
// trips, makePlanner's planners decide exactly as the concrete planners they
// wrap (the reference: TsUnikPlanner, NatsTsPlanner, OccupancyThompsonPlanner
// called directly on the same belief and stream), every planner honours the
// one PlanningParams, a belief of another method is refused, and TS-UnIK's
// beliefs keep the P^2 band from kSquaredBandMinCells cells on.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <set>
#include <stdexcept>
#include <string>

#include "unik_search/core/robot_planner.hpp"
#include "unik_search/core/search_method.hpp"
#include "unik_search/core/sensor.hpp"
#include "unik_search/core/world.hpp"

namespace unik {
namespace {

TEST(MethodRegistry, EveryMethodsNameRoundTripsAndUnknownNamesAreRefused) {
  std::set<std::string> names;
  for (InferenceMethod method : allInferenceMethods()) {
    InferenceMethod parsed = InferenceMethod::kUnik;
    ASSERT_TRUE(parseInferenceMethod(toString(method), &parsed)) << toString(method);
    EXPECT_EQ(parsed, method);
    names.insert(toString(method));
  }
  EXPECT_EQ(names, (std::set<std::string>{"unik", "nats", "lu", "occupancy", "robust", "calibrated", "exact"}));
  EXPECT_EQ(inferenceMethodNames(), "unik, nats, lu, occupancy, robust, calibrated, exact");
  // Robots plan by Thompson sampling: every method but the exact posterior.
  EXPECT_EQ(thompsonInferenceMethods(), (std::vector<InferenceMethod>{InferenceMethod::kUnik, InferenceMethod::kNats,
                                                                       InferenceMethod::kLu, InferenceMethod::kOccupancy,
                                                                       InferenceMethod::kRobust,
                                                                       InferenceMethod::kCalibrated}));
  EXPECT_FALSE(hasThompsonPlanner(InferenceMethod::kExact));
  InferenceMethod untouched = InferenceMethod::kNats;
  EXPECT_FALSE(parseInferenceMethod("Occupancy", &untouched));
  EXPECT_FALSE(parseInferenceMethod("", &untouched));
  EXPECT_EQ(untouched, InferenceMethod::kNats);
}

TEST(MethodRegistry, DefaultNamesTheRobotsDefaultMethod) {
  InferenceMethod parsed = InferenceMethod::kUnik;
  ASSERT_TRUE(parseInferenceMethod("default", &parsed));
  EXPECT_EQ(parsed, kDefaultInferenceMethod);
  EXPECT_EQ(InferenceParams{}.method, kDefaultInferenceMethod);
  // config/robot/default.yaml's inference/method is the same method.
  std::ifstream yaml(UNIK_SOURCE_DIR "/config/robot/default.yaml");
  ASSERT_TRUE(yaml) << "config/robot/default.yaml";
  const std::string text((std::istreambuf_iterator<char>(yaml)), std::istreambuf_iterator<char>());
  std::smatch match;
  ASSERT_TRUE(std::regex_search(text, match, std::regex(R"(\ninference:\s*\n(?:[ \t]+.*\n|\s*\n)*?[ \t]+method:[ \t]*([a-z_]+))")))
      << "no inference/method in config/robot/default.yaml";
  EXPECT_EQ(match[1].str(), toString(kDefaultInferenceMethod));
}

TEST(MethodRegistry, SquareRootIsKeptFrom2048Cells) {
  EXPECT_FALSE(keepSquareRootByDefault(GridGeometry{45, 45, 1.0}));  // 2025 cells
  EXPECT_TRUE(keepSquareRootByDefault(GridGeometry{32, 64, 1.0}));   // 2048
  EXPECT_TRUE(keepSquareRootByDefault(GridGeometry{64, 64, 1.0}));
}

// A belief of `method` after `count` random measurements of a 3-target world.
std::unique_ptr<Estimator> beliefWithHistory(InferenceMethod method, const GridGeometry& grid,
                                             const MethodParams& params, int count, uint64_t seed) {
  Rng rng(seed);
  const World world = World::random(grid, 3, rng);
  const SimulatedSensor sensor(world, SensorModel{});
  const ActionSet actions(grid, params.fov);
  std::unique_ptr<Estimator> belief = makeEstimator(method, grid, params);
  for (int t = 0; t < count; ++t) belief->integrate(sensor.sense(randomAction(actions, rng), 0, t, rng));
  return belief;
}

MethodParams paramsWithTravel(double travel_penalty, double max_travel_cells) {
  MethodParams params = methodParamsForSensor(SensorModel{});
  params.planning.travel_penalty = travel_penalty;
  params.planning.max_travel_cells = max_travel_cells;
  return params;
}

// The decisions of the concrete planner of `method`, called directly.
std::vector<int> referenceDecisions(InferenceMethod method, const ActionSet& actions, const MethodParams& params,
                                    const Estimator& belief, int decisions, uint64_t seed) {
  Rng rng(seed);
  std::vector<int> ids;
  for (int d = 0; d < decisions; ++d) {
    const int cell = d % actions.grid().cellCount();
    Decision decision;
    if (method == InferenceMethod::kNats) {
      NatsTsParams ts = params.nats_ts;
      ts.planning = params.planning;
      decision = NatsTsPlanner(actions, ts).decide(dynamic_cast<const NatsEstimator&>(belief), cell, rng);
    } else if (method == InferenceMethod::kOccupancy || method == InferenceMethod::kRobust ||
               method == InferenceMethod::kCalibrated) {
      OccupancyTsParams ts = params.occupancy_ts;
      ts.planning = params.planning;
      // robust and calibrated: the occupancy planner over the robust likelihood.
      OccupancyParams model = params.occupancy;
      if (method != InferenceMethod::kOccupancy) model.robustness = params.robust;
      decision = OccupancyThompsonPlanner(actions, model, ts).decide(dynamic_cast<const OccupancyFilter&>(belief), cell, rng);
    } else {
      TsUnikParams ts = params.ts_unik;
      ts.planning = params.planning;
      decision = TsUnikPlanner(actions, ts).decide(dynamic_cast<const UnikFilter&>(belief), cell, rng);
    }
    ids.push_back(decision.action.id());
  }
  return ids;
}

class EveryMethod : public ::testing::TestWithParam<InferenceMethod> {};

TEST_P(EveryMethod, MakePlannerDecidesExactlyAsTheConcretePlanner) {
  const GridGeometry grid{8, 8, 15.0};
  const MethodParams params = paramsWithTravel(0.01, 0.0);
  const ActionSet actions(grid, params.fov);
  const std::unique_ptr<Estimator> belief = beliefWithHistory(GetParam(), grid, params, 25, 4);
  const std::unique_ptr<Planner> planner = makePlanner(GetParam(), Policy::kThompson, actions, params);
  Rng rng(99);
  std::vector<int> ids;
  for (int d = 0; d < 12; ++d) ids.push_back(planner->decide(*belief, d % grid.cellCount(), rng).action.id());
  EXPECT_EQ(ids, referenceDecisions(GetParam(), actions, params, *belief, 12, 99));
}

// The one PlanningParams reaches every planner (the copies in three structs
// had drifted: one path kept a travel penalty another dropped).
TEST_P(EveryMethod, EveryPlannerHonoursTheSharedReach) {
  const GridGeometry grid{8, 8, 15.0};
  const MethodParams params = paramsWithTravel(0.0, 1.5);  // the 8 neighbours and the cell itself
  const ActionSet actions(grid, params.fov);
  std::unique_ptr<Estimator> belief = beliefWithHistory(GetParam(), grid, params, 10, 5);
  for (Policy policy : {Policy::kThompson, Policy::kRandom}) {
    const std::unique_ptr<Planner> planner = makePlanner(GetParam(), policy, actions, params, *belief);
    Rng rng(7);
    for (int d = 0; d < 40; ++d) {
      const int from = (d * 13) % grid.cellCount();
      const int to = planner->decide(*belief, from, rng).action.cell;
      if (policy == Policy::kRandom) continue;  // random actions take no travel limit
      EXPECT_LE(std::abs(grid.coord(to).x - grid.coord(from).x), 1) << planner->name() << " " << from << "->" << to;
      EXPECT_LE(std::abs(grid.coord(to).y - grid.coord(from).y), 1) << planner->name() << " " << from << "->" << to;
    }
  }
}

TEST_P(EveryMethod, ExcludedCellsAreNeverChosen) {
  const GridGeometry grid{6, 6, 15.0};
  const MethodParams params = paramsWithTravel(0.0, 0.0);
  const ActionSet actions(grid, params.fov);
  std::unique_ptr<Estimator> belief = beliefWithHistory(GetParam(), grid, params, 10, 6);
  for (Policy policy : {Policy::kThompson, Policy::kRandom}) {
    const std::unique_ptr<Planner> planner = makePlanner(GetParam(), policy, actions, params, *belief);
    std::vector<bool> excluded(static_cast<size_t>(grid.cellCount()), true);
    excluded[7] = excluded[20] = false;
    planner->setExcludedCells(excluded);
    Rng rng(3);
    for (int d = 0; d < 30; ++d) {
      const int cell = planner->decide(*belief, d % grid.cellCount(), rng).action.cell;
      EXPECT_TRUE(cell == 7 || cell == 20) << planner->name() << " chose " << cell;
    }
    planner->setExcludedCells(std::vector<bool>(static_cast<size_t>(grid.cellCount()), true));
    EXPECT_THROW(planner->decide(*belief, 0, rng), std::runtime_error) << planner->name();
  }
}

TEST_P(EveryMethod, ABeliefOfAnotherMethodIsRefusedNamingBoth) {
  const GridGeometry grid{6, 6, 15.0};
  const MethodParams params = paramsWithTravel(0.0, 0.0);
  const ActionSet actions(grid, params.fov);
  const std::unique_ptr<Planner> planner = makePlanner(GetParam(), Policy::kThompson, actions, params);
  // occupancy, robust and calibrated share the filter class and its planner (as unik and lu do).
  const bool occupancy_filter = GetParam() == InferenceMethod::kOccupancy || GetParam() == InferenceMethod::kRobust ||
                                GetParam() == InferenceMethod::kCalibrated;
  const InferenceMethod other = occupancy_filter ? InferenceMethod::kNats : InferenceMethod::kOccupancy;
  std::unique_ptr<Estimator> wrong = makeEstimator(other, grid, params);
  Rng rng(1);
  try {
    planner->decide(*wrong, 0, rng);
    FAIL() << planner->name() << " decided over a " << toString(other) << " belief";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(planner->name()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(toString(other)), std::string::npos) << e.what();
  }
  EXPECT_THROW(planner->attach(*wrong), std::invalid_argument);
  // The random policy takes any belief.
  const std::unique_ptr<Planner> random = makePlanner(GetParam(), Policy::kRandom, actions, params, *wrong);
  EXPECT_STREQ(random->name(), "random");
  EXPECT_NO_THROW(random->decide(*wrong, 0, rng));
}

INSTANTIATE_TEST_SUITE_P(Methods, EveryMethod, ::testing::ValuesIn(thompsonInferenceMethods()),
                         [](const ::testing::TestParamInfo<InferenceMethod>& info) {
                           return std::string(toString(info.param));
                         });

TEST(MakePlanner, NamesThePlannerOfEachMethod) {
  const GridGeometry grid{6, 6, 15.0};
  const MethodParams params = paramsWithTravel(0.0, 0.0);
  const ActionSet actions(grid, params.fov);
  EXPECT_STREQ(makePlanner(InferenceMethod::kUnik, Policy::kThompson, actions, params)->name(), "TS-UnIK");
  EXPECT_STREQ(makePlanner(InferenceMethod::kLu, Policy::kThompson, actions, params)->name(), "TS-UnIK");
  EXPECT_STREQ(makePlanner(InferenceMethod::kNats, Policy::kThompson, actions, params)->name(), "NATS-TS");
  EXPECT_STREQ(makePlanner(InferenceMethod::kOccupancy, Policy::kThompson, actions, params)->name(),
               "TS-occupancy");
  EXPECT_STREQ(makePlanner(InferenceMethod::kRobust, Policy::kThompson, actions, params)->name(), "TS-occupancy");
  EXPECT_STREQ(makePlanner(InferenceMethod::kCalibrated, Policy::kThompson, actions, params)->name(),
               "TS-occupancy");
  EXPECT_STREQ(makePlanner(InferenceMethod::kUnik, Policy::kRandom, actions, params)->name(), "random");
  // The exact posterior: random actions only, a Thompson planner is refused by name.
  EXPECT_STREQ(makePlanner(InferenceMethod::kExact, Policy::kRandom, actions, params)->name(), "random");
  try {
    makePlanner(InferenceMethod::kExact, Policy::kThompson, actions, params);
    FAIL() << "a Thompson planner for the exact posterior";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("exact posterior"), std::string::npos) << e.what();
  }
}

// The band of P^2 is the planner's layout on the belief; the ROS planner
// (RobotPlanner) attaches it exactly as the team simulation does.
bool keepsBand(const Estimator& belief, const ActionSet& actions) {
  const TsUnikPlanner layout(actions, TsUnikParams{});
  return dynamic_cast<const UnikFilter&>(belief).squaredBand(*layout.band()) != nullptr;
}

TEST(MakePlanner, TsUnikBeliefsKeepTheSquaredBandFrom2048Cells) {
  for (const GridGeometry& grid : {GridGeometry{45, 45, 15.0}, GridGeometry{32, 64, 15.0}}) {
    const bool large = grid.cellCount() >= kSquaredBandMinCells;
    InferenceParams inference;
    inference.method = InferenceMethod::kUnik;
    inference.params = paramsWithTravel(0.01, 0.0);
    const ActionSet actions(grid, inference.params.fov);
    std::unique_ptr<Estimator> belief = makeEstimator(inference.method, grid, inference.params);
    makePlanner(inference.method, Policy::kThompson, actions, inference.params, *belief);
    EXPECT_EQ(keepsBand(*belief, actions), large) << grid.cellCount() << " cells, makePlanner";

    std::unique_ptr<Estimator> robot_belief = makeEstimator(inference.method, grid, inference.params);
    const RobotPlanner robot(0, 1, grid, inference.params.fov, inference, Policy::kThompson);
    robot.attach(*robot_belief);
    EXPECT_EQ(keepsBand(*robot_belief, actions), large) << grid.cellCount() << " cells, RobotPlanner";
    EXPECT_STREQ(robot.algorithm(), "TS-UnIK");
  }
}

}  // namespace
}  // namespace unik
