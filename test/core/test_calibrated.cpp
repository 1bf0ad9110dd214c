// The self-calibrating robust filter (method `calibrated`). References: the
// simulated world's own noise (the truth it draws from), a robust filter
// built with the estimated sensor fed the same measurements, and arrival
// orders shuffled against the canonical one.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "unik_search/core/calibrated_occupancy.hpp"
#include "unik_search/core/planner.hpp"
#include "unik_search/core/search_method.hpp"
#include "unik_search/core/sensor.hpp"
#include "unik_search/core/world.hpp"

namespace unik {
namespace {

// The paper's sensor (0.005 l^2, r_u 1, no threshold), the filters' prior.
const SensorModel kPaper{};

// `count` measurements per robot at uniformly random actions, robot j's
// rows drawn by sensors[j]; interleaved by sequence (the canonical order).
std::vector<Measurement> simulate(const World& world, const std::vector<SensorModel>& sensors, int count,
                                  uint64_t seed) {
  const ActionSet actions(world.grid, sensors.front().fov);
  Rng rng(seed);
  std::vector<Measurement> out;
  for (int t = 0; t < count; ++t) {
    for (size_t agent = 0; agent < sensors.size(); ++agent) {
      const SimulatedSensor sensor(world, sensors[agent]);
      out.push_back(sensor.sense(randomAction(actions, rng), static_cast<int>(agent), t, rng));
    }
  }
  return out;
}

MethodParams paperParams() { return methodParamsForSensor(kPaper); }

std::unique_ptr<CalibratedOccupancyFilter> calibratedFilter(const GridGeometry& grid, const MethodParams& params) {
  return std::make_unique<CalibratedOccupancyFilter>(grid, robustOccupancyParams(params), params.calibration);
}

const AgentSensorEstimate& estimateOf(const CalibratedOccupancyFilter& filter, int agent) {
  for (const AgentSensorEstimate& e : filter.sensorCalibration().agents) {
    if (e.agent_id == agent) return e;
  }
  throw std::runtime_error("no estimate for agent " + std::to_string(agent));
}

// One robot's estimate after 300 measurements on a 16x16 world of 5 targets
// drawn from deriveSeed(seed, trial), its rows drawn by `world_sensor`, the
// filter believing the paper sensor.
AgentSensorEstimate estimateAfter300(const SensorModel& world_sensor, uint64_t seed, uint64_t trial) {
  const GridGeometry grid{16, 16, 15.0};
  Rng world_rng(deriveSeed(seed, trial));
  const World world = World::random(grid, 5, world_rng);
  auto filter = calibratedFilter(grid, paperParams());
  for (const Measurement& m : simulate(world, {world_sensor}, 300, deriveSeed(seed + 1, trial))) filter->integrate(m);
  return estimateOf(*filter, 0);
}

// After 300 measurements of one robot on 16x16, k = 5, the coefficient of
// sigma^2(l) = a l^2 against the world's when the world's is 0.5x, 1x or 2x
// the calibration's (prior 0.005), 6 worlds each (seeds 1..6, not chosen).
// Tolerance: at least 5 of the 6 within 30% (the bound) and their
// mean ratio within 0.2 of 1 (the spread over worlds is ~0.1 SD). Measured:
// mean 1.03x / 0.92x / 0.81x; at 2x the estimate is biased low (docs/
// occupancy.md, "Self-calibration": low target readings that look empty)
// and one world of six ends at 0.70x.
// What estimator_node reports in /diagnostics: the calibrated method's
// state through the Estimator it holds (the same object the filter
// updates), and nothing for the methods that do not calibrate.
TEST(SelfCalibration, TheStateIsReportedForTheCalibratedMethodOnly) {
  const GridGeometry grid{8, 8, 15.0};
  Rng rng(5);
  const World world = World::random(grid, 2, rng);
  const std::vector<Measurement> ms = simulate(world, {kPaper}, 60, 6);
  for (InferenceMethod method : {InferenceMethod::kOccupancy, InferenceMethod::kRobust, InferenceMethod::kUnik}) {
    EXPECT_EQ(sensorCalibrationOf(*makeEstimator(method, grid, paperParams())), nullptr) << toString(method);
  }
  std::unique_ptr<Estimator> calibrated = makeEstimator(InferenceMethod::kCalibrated, grid, paperParams());
  for (const Measurement& m : ms) calibrated->integrate(m);
  const SensorCalibrationState* state = sensorCalibrationOf(*calibrated);
  ASSERT_NE(state, nullptr);
  EXPECT_EQ(state, &dynamic_cast<const CalibratedOccupancyFilter&>(*calibrated).sensorCalibration());
  EXPECT_EQ(state->re_estimations, 1);  // 60 measurements: the checkpoint at 50
  EXPECT_EQ(state->measurements_used, 50);
  ASSERT_EQ(state->agents.size(), 1u);
  EXPECT_GT(state->agents[0].coefficient, 0.0);
}

TEST(SelfCalibration, CoefficientWithin30PercentOfTheTruthAfter300Measurements) {
  for (double factor : {0.5, 1.0, 2.0}) {
    SensorModel world_sensor = kPaper;
    world_sensor.target_detection.coefficient = kPaper.target_detection.coefficient * factor;
    const double truth = world_sensor.target_detection.coefficient;
    int within = 0;
    double ratio_sum = 0.0;
    for (uint64_t trial = 1; trial <= 6; ++trial) {
      const AgentSensorEstimate e = estimateAfter300(world_sensor, 1800, trial);
      std::printf("truth %.4f (%.1fx prior), trial %d: a = %.5f (%.2fx truth), e_fa %.4f, target rows %.1f\n", truth,
                  factor, static_cast<int>(trial), e.coefficient, e.coefficient / truth, e.false_alarm, e.target_rows);
      EXPECT_EQ(e.measurements, 300);
      within += std::abs(e.coefficient / truth - 1.0) <= 0.3;
      ratio_sum += e.coefficient / truth;
    }
    EXPECT_GE(within, 5) << "factor " << factor;
    EXPECT_NEAR(ratio_sum / 6.0, 1.0, 0.2) << "factor " << factor;
  }
}

// Clutter (the world's --false-alarm-rate: a share P of empty rows reads
// U[0, 1)) under the paper's sensor: e_fa after 300 measurements within
// 0.02 of P for P = 0, 0.07, 0.16 (prior 0.1; ~5,000 empty rows, the
// binomial SE alone is ~0.005). 4 worlds each.
TEST(SelfCalibration, FalseAlarmShareWithinTwoPointsOfTheWorldsClutter) {
  for (double rate : {0.0, 0.07, 0.16}) {
    SensorModel world_sensor = kPaper;
    world_sensor.false_alarm_rate = rate;
    for (uint64_t trial = 1; trial <= 4; ++trial) {
      const AgentSensorEstimate e = estimateAfter300(world_sensor, 1810, trial);
      std::printf("clutter %.2f, trial %d: e_fa %.4f, a = %.5f\n", rate, static_cast<int>(trial), e.false_alarm,
                  e.coefficient);
      EXPECT_NEAR(e.false_alarm, rate, 0.02) << "clutter " << rate << " trial " << trial;
    }
  }
}

// Two robots on one world, robot 0's camera 0.5x the calibration's noise,
// robot 1's 2x (truths 4x apart): after 300 measurements each, on 4 worlds,
// each robot's estimate is nearer (in log) its own truth than the other's,
// and the two are at least 2x apart. Measured: robot 0 0.88-1.19x its
// truth, robot 1 0.66-0.82x (the bias at 2x of the test above).
TEST(SelfCalibration, PerRobotEstimatesSeparateTwoCamerasOfDifferentNoise) {
  const GridGeometry grid{16, 16, 15.0};
  const MethodParams params = paperParams();
  SensorModel quiet = kPaper, noisy = kPaper;
  quiet.target_detection.coefficient *= 0.5;
  noisy.target_detection.coefficient *= 2.0;
  for (uint64_t trial = 1; trial <= 4; ++trial) {
    Rng world_rng(deriveSeed(1820, trial));
    const World world = World::random(grid, 5, world_rng);
    auto filter = calibratedFilter(grid, params);
    for (const Measurement& m : simulate(world, {quiet, noisy}, 300, deriveSeed(1821, trial))) filter->integrate(m);
    const AgentSensorEstimate& a = estimateOf(*filter, 0);
    const AgentSensorEstimate& b = estimateOf(*filter, 1);
    std::printf("trial %d: robot 0 a = %.5f (truth %.5f), robot 1 a = %.5f (truth %.5f)\n", static_cast<int>(trial),
                a.coefficient, quiet.target_detection.coefficient, b.coefficient, noisy.target_detection.coefficient);
    EXPECT_EQ(a.measurements, 300);
    EXPECT_EQ(b.measurements, 300);
    const double geometric_middle = std::sqrt(quiet.target_detection.coefficient * noisy.target_detection.coefficient);
    EXPECT_LT(a.coefficient, geometric_middle) << "trial " << trial;
    EXPECT_GT(b.coefficient, geometric_middle) << "trial " << trial;
    EXPECT_GE(b.coefficient / a.coefficient, 2.0) << "trial " << trial;
  }
}

bool sameEstimates(const SensorCalibrationState& a, const SensorCalibrationState& b) {
  if (a.measurements_used != b.measurements_used || a.re_estimations != b.re_estimations) return false;
  if (a.agents.size() != b.agents.size()) return false;
  for (size_t i = 0; i < a.agents.size(); ++i) {
    const AgentSensorEstimate& x = a.agents[i];
    const AgentSensorEstimate& y = b.agents[i];
    if (x.agent_id != y.agent_id || x.coefficient != y.coefficient || x.false_alarm != y.false_alarm ||
        x.measurements != y.measurements || x.target_rows != y.target_rows) {
      return false;
    }
  }
  return true;
}

// Order invariance by design: the same 2 x 130 measurements (two robots,
// one with clutter) fed in canonical order, in reverse and shuffled give
// the same estimates and log-odds bit for bit, and so do a filter and its
// clone fed the rest; in between the estimates change only at multiples of
// the interval (50), from the canonical prefix.
TEST(SelfCalibration, SameMeasurementsInAnyOrderGiveTheSameEstimateAndBelief) {
  const GridGeometry grid{12, 12, 15.0};
  const MethodParams params = paperParams();
  Rng world_rng(1830);
  const World world = World::random(grid, 4, world_rng);
  SensorModel cluttered = kPaper;
  cluttered.false_alarm_rate = 0.1;
  const std::vector<Measurement> canonical = simulate(world, {kPaper, cluttered}, 130, 1831);
  ASSERT_TRUE(std::is_sorted(canonical.begin(), canonical.end(), canonicallyBefore));
  auto in_order = calibratedFilter(grid, params);
  int re_estimations = 0;
  for (size_t i = 0; i < canonical.size(); ++i) {
    const SensorCalibrationState before = in_order->sensorCalibration();
    in_order->integrate(canonical[i]);
    const SensorCalibrationState& now = in_order->sensorCalibration();
    const bool checkpoint = (i + 1) % 50 == 0;
    EXPECT_EQ(!sameEstimates(before, now), checkpoint) << "after " << i + 1;
    if (checkpoint) {
      ++re_estimations;
      EXPECT_EQ(now.re_estimations, re_estimations);
      EXPECT_EQ(now.measurements_used, static_cast<long long>(i + 1));
    }
  }
  EXPECT_EQ(in_order->sensorCalibration().re_estimations, 5);  // 260 measurements

  std::vector<Measurement> reversed(canonical.rbegin(), canonical.rend());
  std::vector<Measurement> shuffled = canonical;
  Rng shuffle_rng(1832);
  for (size_t i = shuffled.size(); i > 1; --i) std::swap(shuffled[i - 1], shuffled[shuffle_rng.uniformInt(i)]);
  for (const std::vector<Measurement>* order : {&reversed, &shuffled}) {
    auto other = calibratedFilter(grid, params);
    for (const Measurement& m : *order) other->integrate(m);
    EXPECT_TRUE(sameEstimates(in_order->sensorCalibration(), other->sensorCalibration()));
    EXPECT_EQ(in_order->logOdds(), other->logOdds());
  }
  // A clone continues as the original would.
  auto half = calibratedFilter(grid, params);
  for (size_t i = 0; i < 120; ++i) half->integrate(canonical[i]);
  std::unique_ptr<Estimator> copy = half->clone();
  for (size_t i = 120; i < canonical.size(); ++i) copy->integrate(canonical[i]);
  EXPECT_EQ(dynamic_cast<const CalibratedOccupancyFilter&>(*copy).logOdds(), in_order->logOdds());
}

// Between checkpoints the belief is the robust filter's with the current
// estimate: one robot, 180 measurements (last estimate at 150), against a
// plain robust filter told that coefficient and e_fa, fed the same
// measurements; before the first checkpoint, the robust filter with the
// calibration's sensor itself.
TEST(SelfCalibration, BeliefIsTheRobustFiltersWithTheCurrentEstimate) {
  const GridGeometry grid{12, 12, 15.0};
  const MethodParams params = paperParams();
  Rng world_rng(1840);
  const World world = World::random(grid, 4, world_rng);
  SensorModel world_sensor = kPaper;
  world_sensor.target_detection.coefficient = 0.01;
  const std::vector<Measurement> measurements = simulate(world, {world_sensor}, 180, 1841);
  auto calibrated = calibratedFilter(grid, params);
  auto robust = makeEstimator(InferenceMethod::kRobust, grid, params);
  for (size_t i = 0; i < 49; ++i) {
    calibrated->integrate(measurements[i]);
    robust->integrate(measurements[i]);
  }
  EXPECT_EQ(calibrated->logOdds(), dynamic_cast<const OccupancyFilter&>(*robust).logOdds());
  for (size_t i = 49; i < measurements.size(); ++i) calibrated->integrate(measurements[i]);
  const AgentSensorEstimate& e = estimateOf(*calibrated, 0);
  EXPECT_EQ(calibrated->sensorCalibration().measurements_used, 150);
  EXPECT_NE(e.coefficient, params.occupancy.target_detection.coefficient);
  OccupancyParams told = robustOccupancyParams(params);
  told.target_detection.coefficient = e.coefficient;
  told.robustness.false_alarm = e.false_alarm;
  OccupancyFilter reference(grid, told, "robust");
  for (const Measurement& m : measurements) reference.integrate(m);
  EXPECT_EQ(calibrated->logOdds(), reference.logOdds());
}

TEST(SelfCalibration, InvalidOptionsAreRefusedNamingThem) {
  MethodParams params = paperParams();
  params.calibration.interval = 0;
  EXPECT_NE(params.validate().find("self-calibration interval"), std::string::npos);
  params = paperParams();
  params.calibration.coefficient_prior_rows = std::nan("");
  EXPECT_NE(params.validate().find("coefficient prior rows"), std::string::npos);
  EXPECT_THROW(calibratedFilter(GridGeometry{4, 4, 15.0}, params), std::invalid_argument);
}

}  // namespace
}  // namespace unik
