// unik_bench: Google Benchmark suite for the performance targets in the
// README (UnIK update, TS-UnIK and NATS-TS decisions, NATS posterior,
// occupancy update and decision, the occupancy, robust and calibrated
// filters over a whole mission, update and decision of each method side by
// side) and GEMM256, the machine's own yardstick.
#include <benchmark/benchmark.h>

#include <Eigen/Dense>

#include "unik_search/core/occupancy_planner.hpp"
#include "unik_search/core/planner.hpp"
#include "unik_search/core/search_method.hpp"
#include "unik_search/core/sensor.hpp"

namespace {

using namespace unik;

struct Scenario {
  GridGeometry grid;
  World world;
  ActionSet actions;
  SimulatedSensor sensor;
  Scenario(int size, int targets, uint64_t seed)
      : grid{size, size, 15.0},
        world(makeWorld(grid, targets, seed)),
        actions(grid, FovParams{}),
        sensor(world, SensorModel{}) {}
  static World makeWorld(const GridGeometry& g, int k, uint64_t seed) {
    Rng rng(seed);
    return World::random(g, k, rng);
  }
  // A full-FOV measurement (23 rows) in the middle of the grid that sees a target.
  Measurement fullMeasurement(Rng& rng) const {
    const int c = grid.index(grid.width / 2, grid.height / 2);
    Measurement m = sensor.sense({c, Heading::kEast}, 0, 0, rng);
    m.y[5] = 0.95;  // a detection: Sigma_z gets location terms
    return m;
  }
  void warm(Estimator& e, int measurements, Rng& rng) const {
    for (int t = 0; t < measurements; ++t) e.integrate(sensor.sense(randomAction(actions, rng), 0, t, rng));
  }
  // A UnIK filter after 30 random measurements; variant 0 plain, 1 with the
  // square-root factor, 2 with it and the maintained band of P^2.
  UnikFilter warmFilter(int64_t variant, const std::shared_ptr<const CovarianceBand>& band, Rng& rng) const {
    UnikParams params;
    params.keep_square_root = variant != 0;
    UnikFilter filter(grid, params);
    if (variant == 2) filter.maintainSquaredBand(band);
    warm(filter, 30, rng);
    return filter;
  }
};

// Second argument: 0 plain, 1 with the square-root factor, 2 with the
// square-root factor and the maintained band of P^2 (the large-grid setup).
void BM_UnikUpdate(benchmark::State& state) {
  const Scenario s(static_cast<int>(state.range(0)), 5, 1);
  Rng rng(2);
  UnikFilter filter = s.warmFilter(state.range(1), std::make_shared<CovarianceBand>(s.actions), rng);
  const Measurement m = s.fullMeasurement(rng);
  for (auto _ : state) {
    filter.integrate(m);
    benchmark::DoNotOptimize(filter.meanRef().data());
  }
  state.counters["rows"] = static_cast<double>(m.cells.size());
  state.counters["cells"] = s.grid.cellCount();
}
BENCHMARK(BM_UnikUpdate)->Args({16, 0})->Args({32, 0})->Args({64, 0})->Args({64, 1})->Args({64, 2})->Unit(benchmark::kMicrosecond);

void BM_TsUnikDecision(benchmark::State& state) {
  const Scenario s(static_cast<int>(state.range(0)), 5, 3);
  Rng rng(4);
  const TsUnikPlanner planner(s.actions, TsUnikParams{});
  UnikFilter filter = s.warmFilter(state.range(1), planner.band(), rng);
  for (auto _ : state) {
    const Decision d = planner.decide(filter, s.grid.index(1, 1), rng);
    benchmark::DoNotOptimize(d.score);
  }
  state.counters["actions"] = static_cast<double>(s.actions.feasibleIds().size());
  const double m = s.grid.cellCount();
  state.counters["agent_MiB"] = (m * m * 8.0 * (state.range(1) != 0 ? 2 : 1)) / (1 << 20);
  // The benchmark loop leaves P's upper triangle stale, as after an update:
  // without a maintained band each decision mirrors P to form P^2.
}
BENCHMARK(BM_TsUnikDecision)->Args({16, 0})->Args({32, 0})->Args({64, 0})->Args({64, 1})->Args({64, 2})->Unit(benchmark::kMillisecond);

// One agent's step as in a mission: integrate a measurement, then decide
// (the decision sees P just updated: stale upper triangle, fresh band).
void BM_TsUnikStep(benchmark::State& state) {
  const Scenario s(static_cast<int>(state.range(0)), 5, 9);
  Rng rng(10);
  const TsUnikPlanner planner(s.actions, TsUnikParams{});
  UnikFilter filter = s.warmFilter(state.range(1), planner.band(), rng);
  int t = 0;
  for (auto _ : state) {
    filter.integrate(s.sensor.sense(randomAction(s.actions, rng), 0, t++, rng));
    const Decision d = planner.decide(filter, s.grid.index(1, 1), rng);
    benchmark::DoNotOptimize(d.score);
  }
}
BENCHMARK(BM_TsUnikStep)->Args({16, 0})->Args({64, 1})->Args({64, 2})->Unit(benchmark::kMillisecond);

void BM_NatsPosterior500Rows(benchmark::State& state) {
  const Scenario s(16, 5, 5);
  Rng rng(6);
  NatsEstimator nats(s.grid, NatsParams{});
  int rows = 0;
  for (int t = 0; rows < 500; ++t) {
    const Measurement m = s.sensor.sense(randomAction(s.actions, rng), 0, t, rng);
    rows += static_cast<int>(m.cells.size());
    nats.integrate(m);
  }
  for (auto _ : state) {
    const NatsPosterior post = nats.computePosterior();
    benchmark::DoNotOptimize(post.mean.data());
  }
  state.counters["rows"] = rows;
}
BENCHMARK(BM_NatsPosterior500Rows)->Unit(benchmark::kMicrosecond);

void BM_NatsTsDecision(benchmark::State& state) {
  const Scenario s(16, 5, 7);
  Rng rng(8);
  NatsEstimator nats(s.grid, NatsParams{});
  s.warm(nats, 22, rng);
  nats.posterior();
  const NatsTsPlanner planner(s.actions, NatsTsParams{});
  for (auto _ : state) {
    const Decision d = planner.decide(nats, s.grid.index(1, 1), rng);
    benchmark::DoNotOptimize(d.score);
  }
}
BENCHMARK(BM_NatsTsDecision)->Unit(benchmark::kMicrosecond);

// The occupancy filter after 30 random measurements (r_u = 1, the defaults).
OccupancyFilter warmOccupancy(const Scenario& s, Rng& rng) {
  OccupancyFilter filter(s.grid, OccupancyParams{});
  s.warm(filter, 30, rng);
  return filter;
}

void BM_OccupancyUpdate(benchmark::State& state) {
  const Scenario s(static_cast<int>(state.range(0)), 5, 11);
  Rng rng(12);
  const OccupancyFilter warm = warmOccupancy(s, rng);
  OccupancyFilter filter = warm;
  Measurement m = s.fullMeasurement(rng);
  m.sequence = 1000;  // after the warm-up's: in canonical order, as on a robot
  int since_reset = 0;
  for (auto _ : state) {
    filter.integrate(m);
    benchmark::DoNotOptimize(filter.logOdds().data());
    if (++since_reset == 4096) {  // the filter holds what it integrated: bound it
      state.PauseTiming();
      filter = warm;
      since_reset = 0;
      state.ResumeTiming();
    }
  }
  state.counters["rows"] = static_cast<double>(m.cells.size());
}
BENCHMARK(BM_OccupancyUpdate)->Arg(16)->Arg(256)->Unit(benchmark::kMicrosecond);

// A measurement that arrives after `range(1)` measurements that sort after it
// (a repaired packet): they are rolled back and integrated again. A team of 3
// holding 450 measurements; the time per reintegrated measurement is the
// total over the `reintegrated` counter.
void BM_OccupancyLateArrival(benchmark::State& state) {
  const Scenario s(static_cast<int>(state.range(0)), 5, 15);
  Rng rng(16);
  const int later = static_cast<int>(state.range(1));
  OccupancyFilter held(s.grid, OccupancyParams{});
  Measurement late;
  const int total = 450;
  for (int t = 0; t < total; ++t) {
    const int agent = t % 3;
    Measurement m = s.sensor.sense(randomAction(s.actions, rng), agent, static_cast<uint64_t>(t / 3), rng);
    if (t == total - 1 - later) {
      late = m;  // held back: arrives last
    } else {
      held.integrate(m);
    }
  }
  for (auto _ : state) {
    state.PauseTiming();
    OccupancyFilter filter = held;
    state.ResumeTiming();
    filter.integrate(late);
    benchmark::DoNotOptimize(filter.logOdds().data());
  }
  state.counters["reintegrated"] = later;
}
BENCHMARK(BM_OccupancyLateArrival)->Args({16, 1})->Args({16, 100})->Args({16, 449})->Unit(benchmark::kMicrosecond);

void BM_OccupancyDecision(benchmark::State& state) {
  const Scenario s(static_cast<int>(state.range(0)), 5, 13);
  Rng rng(14);
  const OccupancyThompsonPlanner planner(s.actions, OccupancyParams{}, OccupancyTsParams{});
  const OccupancyFilter filter = warmOccupancy(s, rng);
  for (auto _ : state) {
    const Decision d = planner.decide(filter, s.grid.index(1, 1), rng);
    benchmark::DoNotOptimize(d.score);
  }
  state.counters["actions"] = static_cast<double>(s.actions.feasibleIds().size());
}
BENCHMARK(BM_OccupancyDecision)->Arg(16)->Arg(64)->Arg(256)->Unit(benchmark::kMicrosecond);

// A mission's worth of updates: range(1) random measurements of one robot
// (paper sensor, k = 5) integrated into a fresh filter of method range(0)
// (0 occupancy, 1 robust, 2 calibrated: its re-estimations every 50
// measurements included, each an EM step and a re-integration of all held
// measurements). The per_measurement counter is the mean time per
// measurement over the mission.
void BM_FilterMission(benchmark::State& state) {
  const InferenceMethod methods[] = {InferenceMethod::kOccupancy, InferenceMethod::kRobust,
                                     InferenceMethod::kCalibrated};
  const InferenceMethod method = methods[state.range(0)];
  const int count = static_cast<int>(state.range(1));
  const Scenario s(16, 5, 17);
  Rng rng(18);
  std::vector<Measurement> mission;
  for (int t = 0; t < count; ++t) mission.push_back(s.sensor.sense(randomAction(s.actions, rng), 0, t, rng));
  const MethodParams params = methodParamsForSensor(SensorModel{});
  for (auto _ : state) {
    std::unique_ptr<Estimator> filter = makeEstimator(method, s.grid, params);
    for (const Measurement& m : mission) filter->integrate(m);
    benchmark::DoNotOptimize(filter->mean().data());
  }
  state.SetLabel(toString(method));
  state.counters["per_measurement"] =
      benchmark::Counter(count, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_FilterMission)
    ->Args({0, 300})->Args({1, 300})->Args({2, 300})
    ->Args({0, 1500})->Args({1, 1500})->Args({2, 1500})
    ->Unit(benchmark::kMillisecond);

// One update and one Thompson decision of each filter method on 16x16 after
// 30 random measurements (paper sensor, k = 5), in the same run: range(0) 0
// occupancy, 1 robust, 2 calibrated. The calibrated update is a plain
// integration between its re-estimations (every 50 held measurements: the
// filter is reset before it holds 50; their cost is in BM_FilterMission).
const InferenceMethod kFilterMethods[] = {InferenceMethod::kOccupancy, InferenceMethod::kRobust,
                                          InferenceMethod::kCalibrated};

std::unique_ptr<Estimator> warmMethod(InferenceMethod method, const Scenario& s, const MethodParams& params,
                                      uint64_t seed) {
  std::unique_ptr<Estimator> filter = makeEstimator(method, s.grid, params);
  Rng rng(seed);
  s.warm(*filter, 30, rng);
  return filter;
}

void BM_MethodUpdate(benchmark::State& state) {
  const InferenceMethod method = kFilterMethods[state.range(0)];
  const Scenario s(16, 5, 11);
  const MethodParams params = methodParamsForSensor(SensorModel{});
  std::unique_ptr<Estimator> filter = warmMethod(method, s, params, 12);
  Rng rng(13);
  Measurement m = s.fullMeasurement(rng);
  m.sequence = 1000;  // after the warm-up's: in canonical order, as on a robot
  int since_reset = 0;
  for (auto _ : state) {
    filter->integrate(m);
    benchmark::DoNotOptimize(filter->mean().data());
    if (++since_reset == 19) {  // 30 + 19 held: below the calibrated method's first re-estimation at 50
      state.PauseTiming();
      filter = warmMethod(method, s, params, 12);
      since_reset = 0;
      state.ResumeTiming();
    }
  }
  state.SetLabel(toString(method));
}
BENCHMARK(BM_MethodUpdate)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond);

void BM_MethodDecision(benchmark::State& state) {
  const InferenceMethod method = kFilterMethods[state.range(0)];
  const Scenario s(16, 5, 13);
  const MethodParams params = methodParamsForSensor(SensorModel{});
  const std::unique_ptr<Estimator> filter = warmMethod(method, s, params, 14);
  Rng rng(15);
  const std::unique_ptr<Planner> planner = makePlanner(method, Policy::kThompson, s.actions, params, *filter);
  for (auto _ : state) {
    const Decision d = planner->decide(*filter, s.grid.index(1, 1), rng);
    benchmark::DoNotOptimize(d.score);
  }
  state.SetLabel(toString(method));
}
BENCHMARK(BM_MethodDecision)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond);

// GEMM256: one 256x256x256 double matrix product with Eigen on one core, the
// unit the decision budgets are stated in (this machine's speed
// drifts: compare figures against the GEMM256 of the same run).
void BM_Gemm256(benchmark::State& state) {
  Eigen::setNbThreads(1);
  Rng rng(19);
  Eigen::MatrixXd a(256, 256), b(256, 256), c(256, 256);
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    a.data()[i] = rng.uniform();
    b.data()[i] = rng.uniform();
  }
  for (auto _ : state) {
    c.noalias() = a * b;
    benchmark::DoNotOptimize(c.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_Gemm256)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
