// The robust method (occupancy with clutter and a miss floor in its row
// likelihood) and the simulated world's clutter and confidence distortion.
// References: the mixture densities written out with plain exp() (no log
// space), the bounds derived from the densities' maxima, the calibrated
// ratio, the sampler's raw draws on the same stream, binomial counts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "unik_search/core/planner.hpp"
#include "unik_search/core/search_method.hpp"
#include "unik_search/core/sensor.hpp"
#include "unik_search/core/team_sim.hpp"
#include "unik_search/core/world.hpp"
#include "test_helpers.hpp"

namespace unik {
namespace {

// The camera calibration (config/sensor/camera.yaml): report threshold 0.2.
OccupancyParams cameraParams() {
  OccupancyParams params;
  params.target_detection = {1.828647e-02, 3.271921};
  params.empty_detection = {4.126722e-03, 0.0};
  params.location.radial_sigma_cells = 0.5;
  params.report_threshold = 0.2;
  return params;
}

SensorModel cameraSensor() {
  SensorModel sensor;
  sensor.fov.half_angle_deg = 44.0;
  sensor.target_detection = {1.828647e-02, 3.271921};
  sensor.empty_detection = {4.126722e-03, 0.0};
  sensor.location.radial_sigma_cells = 0.5;
  sensor.report_threshold = 0.2;
  return sensor;
}

// Half-normal density of distance d >= 0 with variance v, by plain exp().
double halfNormal(double d, double v) { return 2.0 / std::sqrt(2.0 * M_PI * v) * std::exp(-d * d / (2.0 * v)); }

// The robust row ratio's bounds: a target's reading at worst is the miss
// (lambda >= e_miss); at best p(y | 1) <= f_1max = halfNormal(0, sigma_1^2)
// against p~(y | 0) >= e_fa / (1 - c), the clutter alone.
double upperBound(const OccupancyParams& p, double range) {
  const double f1max = halfNormal(0.0, p.target_detection.variance(range));
  const double c = p.report_threshold;
  const double miss = p.robustness.miss;
  return std::log(miss + (1.0 - miss) * f1max * (1.0 - c) / p.robustness.false_alarm);
}

using test::rowsMeasurement;

// --- the row likelihood ---

TEST(RobustLikelihood, IsTheMixtureOfCalibratedAndClutterDensities) {
  for (const OccupancyParams& base : {OccupancyParams{}, cameraParams()}) {
    OccupancyParams p = base;
    p.robustness = {0.05, 0.1};
    const double c = p.report_threshold;
    for (double range : {1.0, 2.5, 4.0}) {
      const double v1 = p.target_detection.variance(range);
      const double v0 = p.empty_detection.variance(range);
      for (double y : {0.25, 0.5, 0.75, 0.95}) {
        const double empty = 0.95 * halfNormal(y, v0) + 0.05 / (1.0 - c);
        const double target = 0.9 * halfNormal(1.0 - y, v1) + 0.1 * empty;
        EXPECT_NEAR(rowLogLikelihoodRatio(y, range, p), std::log(target / empty), 1e-9)
            << "range " << range << " y " << y << " c " << c;
      }
      if (c > 0.0) {
        // Below c: the censored masses; the clutter has none there.
        const double below_target = std::erfc((1.0 - c) / std::sqrt(2.0 * v1));
        const double below_empty = 0.95 * std::erf(c / std::sqrt(2.0 * v0));
        const double expected = std::log((0.9 * below_target + 0.1 * below_empty) / below_empty);
        EXPECT_NEAR(rowLogLikelihoodRatio(0.0, range, p), expected, 1e-9) << "range " << range;
      }
    }
  }
}

// No reading moves a row by more than the model can honestly claim: in
// [log e_miss, log(e_miss + (1 - e_miss) (1 - c) f_1max / e_fa)], both ends
// reached where the calibrated densities vanish (a close target read 0, a
// close reading of 1). The calibrated filter's ratio there is +-100 nats.
TEST(RobustLikelihood, OneReadingsEvidenceIsBoundedAndTheBoundsAreReached) {
  for (const OccupancyParams& base : {OccupancyParams{}, cameraParams()}) {
    for (RowRobustness robustness : {RowRobustness{0.05, 0.05}, RowRobustness{0.01, 0.2}, RowRobustness{0.3, 0.01}}) {
      OccupancyParams p = base;
      p.robustness = robustness;
      for (double range = 1.0; range <= 5.0; range += 0.5) {
        const double hi = upperBound(p, range);
        for (int i = 0; i <= 1000; ++i) {
          const double y = i / 1000.0;
          const double a = rowLogLikelihoodRatio(y, range, p);
          ASSERT_TRUE(std::isfinite(a)) << y;
          EXPECT_GE(a, std::log(robustness.miss) - 1e-12) << "y " << y << " range " << range;
          EXPECT_LE(a, hi + 1e-12) << "y " << y << " range " << range;
        }
      }
      // Reached at one cell: the target's density vanishes at y = 0 (paper)
      // and the empty cells' at y = 1.
      if (p.report_threshold == 0.0) {
        EXPECT_NEAR(rowLogLikelihoodRatio(0.0, 1.0, p), std::log(robustness.miss), 1e-9);
        EXPECT_LT(rowLogLikelihoodRatio(0.0, 1.0, base), -99.0);
      }
      EXPECT_NEAR(rowLogLikelihoodRatio(1.0, 1.0, p), upperBound(p, 1.0), 1e-9);
      EXPECT_GT(rowLogLikelihoodRatio(1.0, 1.0, base), 99.0);
    }
  }
}

// First order in eps = e_fa = e_miss, with calibrated densities f_1, f_0 (or
// the censored masses below c, where the clutter has none) and clutter
// density g: the robust log-ratio differs from log(f_1 / f_0) by
// d ~ e_fa (g / f_0 - 1) - e_miss (1 - f_0 / f_1), so |d| <= eps (g / f_0 +
// 1 + 1 + f_0 / f_1). Checked wherever that is <= 1e-3 (the linearization
// holds), with a factor 2 for the second order.
TEST(RobustLikelihood, TendsToTheCalibratedRatioAsBothProbabilitiesVanish) {
  for (const OccupancyParams& base : {OccupancyParams{}, cameraParams()}) {
    const double c = base.report_threshold;
    int checked = 0;
    for (double eps : {1e-6, 1e-9, 1e-12}) {
      OccupancyParams p = base;
      p.robustness = {eps, eps};
      for (double range = 1.0; range <= 5.0; range += 0.25) {
        const double v1 = base.target_detection.variance(range);
        const double v0 = base.empty_detection.variance(range);
        for (int i = 0; i <= 200; ++i) {
          const double y = i / 200.0;
          const bool censored = y < c;
          const double f1 = censored ? std::erfc((1.0 - c) / std::sqrt(2.0 * v1)) : halfNormal(1.0 - y, v1);
          const double f0 = censored ? std::erf(c / std::sqrt(2.0 * v0)) : halfNormal(y, v0);
          const double g = censored ? 0.0 : 1.0 / (1.0 - c);
          if (!(f0 > 0.0 && f1 > 0.0)) continue;
          const double first_order = eps * (g / f0 + 2.0 + f0 / f1);
          if (first_order > 1e-3) continue;
          const double difference =
              std::abs(rowLogLikelihoodRatio(y, range, p) - rowLogLikelihoodRatio(y, range, base));
          EXPECT_LE(difference, 2.0 * first_order) << "eps " << eps << " y " << y << " range " << range;
          ++checked;
        }
      }
    }
    // Of 3 x 17 x 201 = 10251 points; the others have a calibrated density
    // below ~1e-3 / eps (there the floor or the clutter rules, as it should).
    EXPECT_GT(checked, 3000);
  }
}

TEST(RobustLikelihood, RefusesProbabilitiesOutsideItsRange) {
  OccupancyParams p;
  p.robustness = {0.6, 0.05};
  EXPECT_NE(p.validate().find("false-alarm probability"), std::string::npos) << p.validate();
  p.robustness = {0.05, -0.1};
  EXPECT_NE(p.validate().find("miss probability"), std::string::npos) << p.validate();
  p.robustness = {std::nan(""), 0.05};
  EXPECT_FALSE(p.validate().empty());
  EXPECT_THROW(OccupancyFilter(GridGeometry{4, 4, 1.0}, p), std::invalid_argument);
  MethodParams method_params;
  method_params.robust.miss = 0.7;
  EXPECT_NE(method_params.validate().find("miss probability"), std::string::npos);
}

// --- the filter ---

// One measurement moves each cell's log-odds by at most the per-reading
// bound (the assumed-density update mixes the rows' ratios with weights
// summing to 1, so it stays between the smallest and largest of them and 0),
// however extreme its readings: no single reading can take a cell from one
// clamp to the other. The occupancy filter moves the same cells by ~100 nats.
TEST(RobustFilter, OneMeasurementMovesALogOddsByAtMostThePerReadingBound) {
  const GridGeometry grid{9, 9, 15.0};
  MethodParams params = methodParamsForSensor(SensorModel{});
  const ActionSet actions(grid, params.fov);
  const SensingAction action{grid.index(4, 4), Heading::kEast};
  std::vector<int> cells;
  for (const FovCell& row : actions.fov(action.id())) cells.push_back(row.cell);
  ASSERT_GE(cells.size(), 10u);
  const double lo = std::log(params.robust.miss);
  OccupancyParams robust_model = params.occupancy;
  robust_model.robustness = params.robust;
  const double hi = upperBound(robust_model, 1.0);  // the closest row: the largest f_1max
  ASSERT_LT(hi - lo, 2.0 * OccupancyFilter::kMaxLogOdds);
  Rng rng(5);
  for (int trial = 0; trial < 60; ++trial) {
    // Extreme and random readings; from trial 40 on, one row alone (the
    // closest), where nothing else in the measurement can explain it.
    const bool one_row = trial >= 40;
    const std::vector<int> rows = one_row ? std::vector<int>{grid.index(5, 4)} : cells;
    std::vector<double> y(rows.size());
    for (double& v : y) {
      v = trial % 20 == 0 ? 1.0 : trial % 20 == 1 ? 0.0 : (rng.uniform() < 0.5 ? rng.uniform() : 1.0);
    }
    const Measurement m = rowsMeasurement(grid, action, rows, y);
    const std::unique_ptr<Estimator> robust = makeEstimator(InferenceMethod::kRobust, grid, params);
    const std::unique_ptr<Estimator> occupancy = makeEstimator(InferenceMethod::kOccupancy, grid, params);
    // A history first, so cells start away from the prior.
    for (int t = 0; t < 3; ++t) {
      std::vector<double> earlier(cells.size());
      for (double& v : earlier) v = rng.uniform();
      robust->integrate(rowsMeasurement(grid, action, cells, earlier));
    }
    const Eigen::VectorXd before = dynamic_cast<const OccupancyFilter&>(*robust).logOdds();
    robust->integrate(m);
    occupancy->integrate(m);
    const Eigen::VectorXd change = dynamic_cast<const OccupancyFilter&>(*robust).logOdds() - before;
    EXPECT_GE(change.minCoeff(), lo - 1e-9) << "trial " << trial;
    EXPECT_LE(change.maxCoeff(), hi + 1e-9) << "trial " << trial;
    if (one_row && y[0] == 1.0) {
      // The calibrated filter: ~ 100 nats plus the log of the own-cell landing mass.
      const Eigen::VectorXd occupancy_change =
          dynamic_cast<const OccupancyFilter&>(*occupancy).logOdds().array() - std::log(0.02 / 0.98);
      EXPECT_GT(occupancy_change.cwiseAbs().maxCoeff(), hi - lo) << "trial " << trial;
    }
  }
}

TEST(RobustFilter, RefusesNanAndOutOfRangeReadingsAndCountsThem) {
  const GridGeometry grid{6, 6, 15.0};
  const MethodParams params = methodParamsForSensor(SensorModel{});
  OccupancyFilter filter(grid, robustOccupancyParams(params), "robust");
  EXPECT_EQ(filter.name(), "robust");
  const SensingAction action{grid.index(0, 0), Heading::kEast};
  const std::vector<int> cells = {grid.index(1, 0), grid.index(2, 0), grid.index(2, 1)};
  const Eigen::VectorXd prior = filter.logOdds();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  filter.integrate(rowsMeasurement(grid, action, cells, {0.9, nan, 0.1}));
  filter.integrate(rowsMeasurement(grid, action, cells, {0.9, 1.5, 0.1}));
  filter.integrate(rowsMeasurement(grid, action, cells, {-0.01, 0.5, 0.1}));
  filter.integrate(rowsMeasurement(grid, action, cells, {0.9, inf, 0.1}));
  Measurement bad_range = rowsMeasurement(grid, action, cells, {0.9, 0.5, 0.1});
  bad_range.ranges[1] = nan;
  filter.integrate(bad_range);
  Measurement off_grid = rowsMeasurement(grid, action, cells, {0.9, 0.5, 0.1});
  off_grid.cells[2] = grid.cellCount();
  filter.integrate(off_grid);
  EXPECT_EQ(filter.measurementsRefused(), 6);
  EXPECT_EQ(filter.measurementsRefused(MeasurementError::kNonFinite), 3);
  EXPECT_EQ(filter.measurementsRefused(MeasurementError::kValueOutOfRange), 2);
  EXPECT_EQ(filter.measurementsRefused(MeasurementError::kCellOffGrid), 1);
  EXPECT_EQ(filter.measurementsIntegrated(), 0);
  EXPECT_TRUE(filter.logOdds() == prior);
  // A valid one is integrated: low readings lower every row's cell.
  filter.integrate(rowsMeasurement(grid, action, cells, {0.05, 0.05, 0.05}));
  EXPECT_EQ(filter.measurementsIntegrated(), 1);
  for (int cell : cells) EXPECT_LT(filter.logOdds()[cell], prior[cell]) << cell;
  EXPECT_TRUE(filter.logOdds().allFinite());
}

// End to end, 8x8, k = 2, the camera sensor, random actions, T = 600: the
// world's detector false-alarms on 7% of empty rows (uniform above its 0.2
// threshold), which the agents' calibration does not know. Recovered: full
// recovery at the end of the budget. Measured on these 24 worlds: see below.
TEST(RobustSearch, RecoversUnderSevenPercentFalseAlarmsWhereOccupancyDoesNot) {
  const GridGeometry grid{8, 8, 15.0};
  const SensorModel agents = cameraSensor();
  SensorModel world_sensor = agents;
  world_sensor.false_alarm_rate = 0.07;
  MethodParams params = methodParamsForSensor(agents);
  params.occupancy.prior_probability = 2.0 / 64.0;
  TeamParams team;
  team.max_measurements = 600;
  int robust_held = 0;
  int occupancy_held = 0;
  const int trials = 24;
  for (int trial = 0; trial < trials; ++trial) {
    Rng rng(deriveSeed(2718, trial));
    const World world = World::random(grid, 2, rng);
    const std::vector<TrialTrace> traces = runRandomPolicyTrial(
        world, world_sensor, {InferenceMethod::kOccupancy, InferenceMethod::kRobust}, params, team, trial);
    occupancy_held += traces[0].recovered.back();
    robust_held += traces[1].recovered.back();
  }
  RecordProperty("robust_recovered", robust_held);
  RecordProperty("occupancy_recovered", occupancy_held);
  std::printf("recovered at T = 600 of %d: robust %d, occupancy %d\n", trials, robust_held, occupancy_held);
  EXPECT_GE(robust_held, trials * 3 / 4) << "robust " << robust_held << ", occupancy " << occupancy_held;
  EXPECT_LE(occupancy_held, trials / 4) << "robust " << robust_held << ", occupancy " << occupancy_held;
}

// --- the world's clutter and confidence distortion ---

// Off by default: the sensor draws exactly the stream it drew before the
// knobs existed (noise, threshold, nothing else), so every CSV is unchanged.
TEST(WorldClutter, DefaultsDrawTheSameStreamAsTheBareNoiseModel) {
  const GridGeometry grid{10, 10, 15.0};
  Rng world_rng(3);
  const World world = World::random(grid, 6, world_rng);
  for (const SensorModel& model : {SensorModel{}, cameraSensor()}) {
    const SimulatedSensor sensor(world, model);
    const ActionSet actions(grid, model.fov);
    Rng a(11), b(11);
    for (int t = 0; t < 200; ++t) {
      const SensingAction action = SensingAction::fromId(actions.feasibleIds()[(t * 37) % actions.feasibleIds().size()]);
      const Measurement m = sensor.sense(action, 0, t, a);
      const std::vector<FovCell> fov = fieldOfView(grid, action, model.fov);
      const std::vector<double> xi = perceivedLabels(world, fov, action, model.location, b);
      ASSERT_EQ(m.y.size(), fov.size());
      for (size_t q = 0; q < fov.size(); ++q) {
        const double raw = noisyDetection(xi[q], fov[q].range_cells, model.detectionFor(xi[q]), b, model.noise_shape);
        ASSERT_EQ(m.y[q], raw < model.report_threshold ? 0.0 : raw) << "t " << t << " row " << q;
      }
    }
    EXPECT_EQ(a.uniform(), b.uniform());
  }
}

// A share P of empty rows reads clutter, uniform on [c, 1): counted on an
// empty world whose own noise never reaches c (sigma 0.01 against c = 0.2,
// 20 sigma), within 5 binomial standard deviations; their mean within 5
// standard errors of (1 + c) / 2.
TEST(WorldClutter, FalseAlarmShareOfEmptyRowsIsTheRate) {
  const GridGeometry grid{12, 12, 15.0};
  const World empty = World::fromTargets(grid, {});
  for (double rate : {0.01, 0.07, 0.16}) {
    SensorModel model = cameraSensor();
    model.empty_detection = {1e-4, 0.0};
    model.false_alarm_rate = rate;
    const SimulatedSensor sensor(empty, model);
    const ActionSet actions(grid, model.fov);
    Rng rng(deriveSeed(17, static_cast<uint64_t>(rate * 1000)));
    long long rows = 0, alarms = 0;
    double sum = 0.0, sum_squares = 0.0, lowest = 1.0;
    for (int t = 0; t < 3000; ++t) {
      const Measurement m = sensor.sense(randomAction(actions, rng), 0, t, rng);
      for (double y : m.y) {
        ++rows;
        if (y == 0.0) continue;
        ++alarms;
        sum += y;
        sum_squares += y * y;
        lowest = std::min(lowest, y);
      }
    }
    const double share = static_cast<double>(alarms) / rows;
    EXPECT_NEAR(share, rate, 5.0 * std::sqrt(rate * (1.0 - rate) / rows)) << rows << " rows";
    const double mean = sum / alarms;
    EXPECT_NEAR(mean, 0.6, 5.0 * std::sqrt(0.8 * 0.8 / 12.0 / alarms));
    EXPECT_NEAR(sum_squares / alarms - mean * mean, 0.8 * 0.8 / 12.0, 0.01);  // variance of U[0.2, 1)
    EXPECT_GE(lowest, 0.2);
  }
  // Target rows are never replaced: xi = 1 reads its confidence, whatever the rate.
  SensorModel always = cameraSensor();
  always.false_alarm_rate = 1.0;
  Rng rng(1);
  for (double confidence : {0.0, 0.1, 0.5, 0.93}) {
    EXPECT_EQ(reportedReading(1.0, confidence, always, rng), confidence < 0.2 ? 0.0 : confidence);
    const double clutter = reportedReading(0.0, confidence, always, rng);
    EXPECT_GE(clutter, 0.2);
    EXPECT_LT(clutter, 1.0);
  }
}

// y -> y^gamma on the same draws: the paper's sensor (no threshold) reads
// exactly y^gamma on every row; the camera's (c = 0.2) with gamma 2 reads
// y^2 where that is >= 0.2 and 0 elsewhere (a reading below c stays below).
TEST(WorldClutter, ConfidenceGammaRaisesEveryReadingToTheGamma) {
  const GridGeometry grid{10, 10, 15.0};
  Rng world_rng(8);
  const World world = World::random(grid, 10, world_rng);
  for (const SensorModel& base : {SensorModel{}, cameraSensor()}) {
    for (double gamma : {0.5, 2.0}) {
      if (base.report_threshold > 0.0 && gamma < 1.0) continue;  // raw readings below c are not seen
      SensorModel distorted = base;
      distorted.confidence_gamma = gamma;
      const SimulatedSensor plain(world, base), bent(world, distorted);
      const ActionSet actions(grid, base.fov);
      Rng a(21), b(21);
      int above = 0;
      for (int t = 0; t < 300; ++t) {
        const SensingAction action = SensingAction::fromId(actions.feasibleIds()[(t * 13) % actions.feasibleIds().size()]);
        const Measurement y = plain.sense(action, 0, t, a);
        const Measurement z = bent.sense(action, 0, t, b);
        for (size_t q = 0; q < y.y.size(); ++q) {
          const double expected = std::pow(y.y[q], gamma);
          if (base.report_threshold == 0.0) {
            ASSERT_NEAR(z.y[q], expected, 1e-15);
          } else {
            ASSERT_EQ(z.y[q], expected >= base.report_threshold ? expected : 0.0) << y.y[q];
          }
          above += z.y[q] > 0.0;
        }
      }
      EXPECT_GT(above, 100);
    }
  }
  SensorModel bad;
  bad.confidence_gamma = 0.0;
  EXPECT_NE(bad.validate().find("confidence gamma"), std::string::npos);
  bad = SensorModel{};
  bad.false_alarm_rate = 1.5;
  EXPECT_NE(bad.validate().find("false-alarm rate"), std::string::npos);
}

}  // namespace
}  // namespace unik
