// unik_ros_bench: what the ROS path costs next to the core. BM_LockstepTeam
// runs the simulated team of sim_team.launch in one process (the same
// decisions as the ROS run of that seed), so its decisions/s per robot is the
// ceiling the ROS demo is compared against; the message benchmarks give the
// per-message conversion and serialization cost the ROS path adds.
#include <benchmark/benchmark.h>
#include <ros/serialization.h>

#include "unik_search/core/robot_planner.hpp"
#include "unik_search/core/sensor.hpp"
#include "unik_search/core/belief_tracker.hpp"
#include "unik_search/ros/conversions.hpp"
#include "unik_search/core/lockstep_sim.hpp"

namespace {

unik::LockstepTeamConfig demoConfig(int agents, int side, int targets, int seed) {
  unik::LockstepTeamConfig c;
  c.grid.width = side;
  c.grid.height = side;
  c.agents = agents;
  c.targets = targets;
  c.seed = static_cast<uint64_t>(seed);
  c.max_measurements = 800;
  // config/robot/default.yaml
  c.inference.params.planning.travel_penalty = 0.01;
  return c;
}

// Args: agents, grid side, targets, seed. The default demo is {4, 16, 5, 7}.
void BM_LockstepTeam(benchmark::State& state) {
  const auto config = demoConfig(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)),
                                 static_cast<int>(state.range(2)), static_cast<int>(state.range(3)));
  unik::LockstepTeamResult result;
  uint64_t decisions = 0;
  for (auto _ : state) {
    result = unik::runLockstepTeam(config);
    decisions += result.decisions;
  }
  state.counters["measurements"] = result.measurements;
  state.counters["recovered"] = result.recovered ? 1 : 0;
  state.counters["decisions/s/robot"] =
      benchmark::Counter(static_cast<double>(decisions) / config.agents, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_LockstepTeam)->Args({4, 16, 5, 7})->Args({2, 8, 2, 7})->Unit(benchmark::kSecond)->Iterations(1);

template <class Message>
void roundTrip(const Message& msg, Message* out) {
  const uint32_t size = ros::serialization::serializationLength(msg);
  std::vector<uint8_t> buffer(size);
  ros::serialization::OStream ostream(buffer.data(), size);
  ros::serialization::serialize(ostream, msg);
  ros::serialization::IStream istream(buffer.data(), size);
  ros::serialization::deserialize(istream, *out);
}

// planner_node's decision: its replica (BeliefTracker) and RobotPlanner,
// TS-UnIK over UnIK on SIDE x SIDE after 20 measurements. Args: side, path:
// 0 the ROS path before the method registry (no P^2 band, no square root,
// as planner_node ran until 2026-12-22), 1 today's (RobotPlanner::attach:
// the band from 2048 cells, keep_square_root from 2048 cells, as unik_sim).
void BM_PlannerNodeDecision(benchmark::State& state) {
  const int side = static_cast<int>(state.range(0));
  const bool registry_path = state.range(1) != 0;
  const unik::GridGeometry grid{side, side, 15.0};
  unik::InferenceParams inference;
  inference.method = unik::InferenceMethod::kUnik;
  inference.params = unik::methodParamsForSensor(unik::SensorModel{});
  inference.params.planning.travel_penalty = 0.01;
  inference.params.unik.keep_square_root = registry_path && unik::keepSquareRootByDefault(grid);
  unik::BeliefTracker replica(0, 1, grid, inference.params.fov, inference);
  unik::RobotPlanner planner(0, 7, grid, inference.params.fov, inference, unik::Policy::kThompson);
  if (registry_path) replica.attachPlanner(planner);
  unik::Rng rng(3);
  const unik::World world = unik::World::random(grid, 5, rng);
  const unik::SimulatedSensor sensor(world, unik::SensorModel{});
  for (uint64_t t = 0; t < 20; ++t) {
    replica.offer(sensor.sense(unik::randomAction(planner.actions(), rng), 0, t, rng), 0);
  }
  int cell = 0;
  for (auto _ : state) {
    cell = planner.decide(replica.estimator(), cell).cell;
    benchmark::DoNotOptimize(cell);
  }
}
BENCHMARK(BM_PlannerNodeDecision)->Args({64, 0})->Args({64, 1})->Args({16, 0})->Args({16, 1})
    ->Unit(benchmark::kMillisecond);

// A 16x16 belief: core -> message -> bytes -> message -> core.
void BM_BeliefMessage(benchmark::State& state) {
  unik::GridGeometry grid;
  unik::BeliefTracker tracker(0, 4, grid, unik::FovParams{}, unik::InferenceParams{});
  for (auto _ : state) {
    const unik::BeliefState belief = tracker.state();
    unik_search::Belief msg;
    unik::node::toMessage(belief, &msg);
    unik_search::Belief received;
    roundTrip(msg, &received);
    unik::BeliefState back;
    benchmark::DoNotOptimize(unik::node::fromMessage(received, &back));
  }
}
BENCHMARK(BM_BeliefMessage)->Unit(benchmark::kMicrosecond);

// One measurement of the paper's sensor: the same round trip.
void BM_MeasurementMessage(benchmark::State& state) {
  unik::GridGeometry grid;
  unik::Rng rng(3);
  const unik::World world = unik::World::random(grid, 5, rng);
  const unik::SimulatedSensor sensor(world, unik::SensorModel{});
  const unik::Measurement m = sensor.sense({8 * 16 + 8, unik::Heading::kNorth}, 1, 7, rng);
  for (auto _ : state) {
    unik_search::Measurement msg;
    unik::node::toMessage(m, grid, &msg);
    unik_search::Measurement received;
    roundTrip(msg, &received);
    unik::Measurement back;
    benchmark::DoNotOptimize(unik::node::fromMessage(received, &back));
  }
}
BENCHMARK(BM_MeasurementMessage)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
