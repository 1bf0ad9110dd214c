// The exact Bayes posterior over target sets (ExactPosterior): its parts
// against closed forms and the simulator's own sampler, the whole against
// brute-force enumeration with golden values worked out beside each case,
// its calibration against simulated ground truth, and the occupancy
// filter's marginals against it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "test_helpers.hpp"
#include "tiny_models.hpp"
#include "unik_search/core/exact_posterior.hpp"
#include "unik_search/core/operator_observation.hpp"
#include "unik_search/core/planner.hpp"
#include "unik_search/core/search_method.hpp"
#include "unik_search/core/world.hpp"

namespace unik {
namespace {

double phi(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

using test::rowsMeasurement;
using test::exactParams;
using test::tinyModel;

// --- parts ---

// The quadrature against the error function: P(a <= |n| <= b) =
// erf(b / (sigma sqrt 2)) - erf(a / (sigma sqrt 2)); a far tail through its log:
// log erfc(x) = -x^2 - log(x sqrt(pi)) + log(1 - 1/(2x^2) + 3/(4x^4) - 15/(8x^6)) + O(x^-8).
TEST(ExactPosteriorParts, QuadratureMatchesTheErrorFunction) {
  for (double variance : {1e-4, 0.005, 0.04, 0.5, 4.0}) {
    const double s = std::sqrt(2.0 * variance);
    for (auto [a, b] : {std::pair{0.0, 1.0}, {0.0, 0.2}, {0.8, 1.0}, {0.3, 0.31}}) {
      const double expected = std::erf(b / s) - std::erf(a / s);
      EXPECT_NEAR(halfNormalMassByQuadrature(a, b, variance), expected, 1e-12 + 1e-10 * expected)
          << variance << " [" << a << ", " << b << "]";
    }
    const double tail = std::erfc(1.0 / s);
    if (tail > 1e-300) {
      EXPECT_NEAR(halfNormalMassByQuadrature(1.0, INFINITY, variance), tail, 1e-10 * tail) << variance;
    }
  }
  // sigma 0.01: P(|n| > 0.8) = erfc(56.57) ~ 1e-1391, far below a double; its log is kept.
  const double x = 0.8 / std::sqrt(2.0 * 1e-4);
  const double log_tail = -x * x - std::log(x * std::sqrt(M_PI)) +
                          std::log(1.0 - 1.0 / (2 * x * x) + 3.0 / (4 * std::pow(x, 4)) - 15.0 / (8 * std::pow(x, 6)));
  EXPECT_NEAR(logHalfNormalMassByQuadrature(0.8, INFINITY, 1e-4), log_tail, 1e-9 * std::abs(log_tail));
}

// Along a grid axis the landing cells are intervals of the perceived range
// s ~ N(1, 0.5^2) of a target one cell east: offset k holds s in [k - 1/2, k + 1/2).
TEST(ExactPosteriorParts, LandingAlongAnAxisIsTheNormalMassOfEachCellsInterval) {
  const ExactLanding l = exactLanding(1, 0, 0.5);
  std::map<std::pair<int, int>, double> got;
  double total = l.behind;
  for (const auto& e : l.entries) {
    got[{e.dx, e.dy}] += e.probability;
    total += e.probability;
  }
  EXPECT_NEAR(l.behind, phi(-2.0), 1e-15);
  EXPECT_NEAR(got[std::make_pair(0, 0)], phi(-1.0) - phi(-2.0), 1e-14);  // s in [0, 1/2): the robot's own cell
  EXPECT_NEAR(got[std::make_pair(1, 0)], phi(1.0) - phi(-1.0), 1e-14);
  EXPECT_NEAR(got[std::make_pair(2, 0)], phi(3.0) - phi(1.0), 1e-14);
  EXPECT_NEAR(got[std::make_pair(3, 0)], phi(5.0) - phi(3.0), 1e-14);
  EXPECT_NEAR(total, 1.0, 1e-14);
  for (const auto& e : l.entries) EXPECT_EQ(e.dy, 0);
  // No location noise: the target's own cell.
  const ExactLanding sure = exactLanding(2, -3, 0.0);
  ASSERT_EQ(sure.entries.size(), 1u);
  EXPECT_EQ(sure.entries[0].dx, 2);
  EXPECT_EQ(sure.entries[0].dy, -3);
  EXPECT_EQ(sure.entries[0].probability, 1.0);
}

// Off the axes, against the simulator's sampler (perceivedLabels) itself: the
// frequency of each landed row over 200,000 draws within 5 binomial SE.
TEST(ExactPosteriorParts, LandingMatchesTheSimulatorsSampler) {
  const GridGeometry grid{11, 11, 1.0};
  const int origin = grid.index(5, 5);
  // A field of view of the whole grid (half-angle 180, range 15): every landing is a row.
  FovParams fov;
  fov.half_angle_deg = 180.0;
  fov.max_range_cells = 15.0;
  const SensingAction action{origin, Heading::kEast};
  const std::vector<FovCell> rows = fieldOfView(grid, action, fov);
  for (auto [dx, dy, r_u] : {std::tuple{3, 1, 1.0}, {2, 2, 0.7}, {-1, 4, 1.5}, {1, 1, 1.0}}) {
    const World world = World::fromTargets(grid, {grid.index(5 + dx, 5 + dy)});
    const LocationNoiseModel location{r_u};
    Rng rng(17);
    std::map<int, int> landed;
    const int draws = 200000;
    for (int d = 0; d < draws; ++d) {
      const std::vector<double> xi = perceivedLabels(world, rows, action, location, rng);
      for (size_t q = 0; q < xi.size(); ++q) {
        if (xi[q] > 0.5) landed[rows[q].cell]++;
      }
    }
    const ExactLanding l = exactLanding(dx, dy, r_u);
    std::map<int, double> expected;
    for (const auto& e : l.entries) {
      if (grid.contains(5 + e.dx, 5 + e.dy) && !(e.dx == 0 && e.dy == 0)) expected[grid.index(5 + e.dx, 5 + e.dy)] += e.probability;
    }
    for (const auto& [cell, p] : expected) {
      const double se = std::sqrt(p * (1.0 - p) / draws);
      EXPECT_NEAR(landed[cell] / double(draws), p, 5.0 * se + 1e-6) << dx << "," << dy << " r_u " << r_u << " cell " << cell;
    }
    for (const auto& [cell, n] : landed) EXPECT_TRUE(expected.count(cell) || n < 5) << "unexpected landing " << cell;
  }
}

// --- brute-force golden cases ---

// Case A: a 3x1 grid, the robot in cell 0 looking east: rows cell 1 (l = 1)
// and cell 2 (l = 2); cell 0 is never seen. r_u = 0.5, truncated noise,
// K_max = 2 (7 hypotheses). A target in cell 1 lands in row 1 w.p.
// Phi(1) - Phi(-1) = 0.682689, in row 2 w.p. Phi(3) - Phi(1) = 0.157305, else
// missed (0.160005); one in cell 2: row 1 0.157305, row 2 0.682689. Rows read
// the truncated half-normal density f_v(d) = 2 phi(d / sigma) / (sigma erf(1 / (sigma sqrt 2))),
// lit at d = 1 - y with v = 0.04 l^2, dark at d = y with v = 0.01 l^2. P(y | S)
// = sum over the in-view targets' landing outcomes of their probability times
// prod_rows f(lit or dark). Worked out by enumerating the 7 hypotheses and
// every outcome (Python, math.erf):
//  y = (0.9, 0.1): log P(y|S) - log P(y|{}) = 39.3001382464 ({1}),
//    37.8322869722 ({2}), 38.3507906969 ({1,2}); P(occupied) =
//    (0.0969506932672, 0.818440989909, 0.21205207742)
//  then y = (0.3, 0.7): (0.0965672127332, 0.518796792794, 0.515531079874).
TEST(ExactPosterior, TinyCaseAMatchesBruteForce) {
  const GridGeometry grid{3, 1, 1.0};
  ExactPosterior exact(grid, tinyModel(0.5), exactParams(2, DetectionNoiseShape::kTruncated));
  EXPECT_EQ(exact.hypothesisCount(), 7);
  const SensingAction east{0, Heading::kEast};
  const Measurement first = rowsMeasurement(grid, east, {1, 2}, {0.9, 0.1});
  EXPECT_NEAR(exact.logLikelihood(first, {1}), 39.3001382464, 1e-8);
  EXPECT_NEAR(exact.logLikelihood(first, {2}), 37.8322869722, 1e-8);
  EXPECT_NEAR(exact.logLikelihood(first, {1, 2}), 38.3507906969, 1e-8);
  EXPECT_NEAR(exact.logLikelihood(first, {0, 1}), 39.3001382464, 1e-8);  // cell 0 is out of view
  exact.integrate(first);
  Eigen::VectorXd p = exact.mean();
  EXPECT_NEAR(p[0], 0.0969506932672, 1e-9);
  EXPECT_NEAR(p[1], 0.818440989909, 1e-9);
  EXPECT_NEAR(p[2], 0.21205207742, 1e-9);
  EXPECT_EQ(exact.support(), std::vector<int>{1});
  exact.integrate(rowsMeasurement(grid, east, {1, 2}, {0.3, 0.7}));
  p = exact.mean();
  EXPECT_NEAR(p[0], 0.0965672127332, 1e-9);
  EXPECT_NEAR(p[1], 0.518796792794, 1e-9);
  EXPECT_NEAR(p[2], 0.515531079874, 1e-9);
  EXPECT_EQ(exact.support(), (std::vector<int>{1, 2}));
  EXPECT_NEAR(exact.varianceDiagonal()[1], p[1] * (1 - p[1]), 1e-15);
  EXPECT_EQ(exact.measurementsIntegrated(), 2);
}

// Case B: a 2x2 grid (cells 0 1 / 2 3), the robot in cell 0 looking east:
// rows cell 1 (l = 1) and cell 3 (l = sqrt 2, on the 45 deg edge); r_u = 0:
// a target lights its own row. Clipped noise puts point masses at y = 0 (a
// target's reading clipped, P(|n| >= 1)) and y = 1 (an empty cell's). Read
// y = 1 in cell 1 (only an empty cell has mass there: no target in 1) and
// y = 0 in cell 3 (only a target: a target in 3). Of the 11 hypotheses, {3},
// {0,3}, {2,3} remain, with prior weights r, r^2, r^2, r = 0.1 / 0.9:
// P(cell 0) = P(cell 2) = r^2 / (r + 2 r^2) = r / (1 + 2r) = 1/11.
TEST(ExactPosterior, TinyCaseBClippedPointMassesDecide) {
  const GridGeometry grid{2, 2, 1.0};
  const SensingAction east{0, Heading::kEast};
  const std::vector<FovCell> fov = fieldOfView(grid, east, FovParams{});
  ASSERT_EQ(fov.size(), 2u);
  EXPECT_EQ(fov[0].cell, 1);
  EXPECT_EQ(fov[1].cell, 3);
  ExactPosterior exact(grid, tinyModel(0.0), exactParams(2, DetectionNoiseShape::kClipped));
  EXPECT_EQ(exact.hypothesisCount(), 11);
  exact.integrate(rowsMeasurement(grid, east, {1, 3}, {1.0, 0.0}));
  const Eigen::VectorXd p = exact.mean();
  EXPECT_NEAR(p[0], 1.0 / 11.0, 1e-14);
  EXPECT_EQ(p[1], 0.0);
  EXPECT_NEAR(p[2], 1.0 / 11.0, 1e-14);
  EXPECT_NEAR(p[3], 1.0, 1e-15);
  EXPECT_EQ(exact.measurementsInconsistent(), 0);
}

// Case C: case B's geometry with a report threshold c = 0.2: cell 1 reads 0
// (below c: P(|n_1| > 0.8) = 2 (1 - Phi(4)) = 6.33425e-5 if a target is
// there, P(|n_0| < 0.2) = 2 Phi(2) - 1 = 0.954500 if empty), cell 3 reads
// 0.95 (half-normal densities: lit at 0.05 with v = 0.08, dark at 0.95 with
// v = 0.02). Enumerating the 11 hypotheses (Python, math.erf): P(occupied) =
// (0.090908542493, 6.03287004913e-06, 0.090908542493, 0.999999997065).
TEST(ExactPosterior, TinyCaseCCensoredReadings) {
  const GridGeometry grid{2, 2, 1.0};
  const SensingAction east{0, Heading::kEast};
  ExactPosterior exact(grid, tinyModel(0.0, 0.2), exactParams(2, DetectionNoiseShape::kClipped));
  exact.integrate(rowsMeasurement(grid, east, {1, 3}, {0.0, 0.95}));
  const Eigen::VectorXd p = exact.mean();
  EXPECT_NEAR(p[0], 0.090908542493, 1e-11);
  EXPECT_NEAR(p[1], 6.03287004913e-06, 1e-15);
  EXPECT_NEAR(p[2], 0.090908542493, 1e-11);
  EXPECT_NEAR(p[3], 0.999999997065, 1e-11);
}

// An operator's confirm of cell 0 on a 2x1 grid (K_max 2): weights 1, r, r, r^2
// for {}, {0}, {1}, {0,1} with r = 1/9; the report multiplies those holding 0
// by c / (1 - c) = 9: P(cell 0) = (9r + 9r^2) / (1 + 10r + 9r^2) = 1/2.
TEST(ExactPosterior, OperatorObservationIsItsLikelihoodRatio) {
  const GridGeometry grid{2, 1, 1.0};
  ExactPosterior exact(grid, tinyModel(1.0), exactParams(2, DetectionNoiseShape::kTruncated));
  exact.integrate(operatorObservation(0, 0, 0, true, 0.9));
  const Eigen::VectorXd p = exact.mean();
  EXPECT_NEAR(p[0], 0.5, 1e-14);
  EXPECT_NEAR(p[1], 0.1, 1e-14);  // (r + 9 r^2) / (1 + 10 r + 9 r^2) = 0.1: cell 1's odds stay r
}

// One close reading carries ~e^100 of evidence (y = 1 at l = 1, sigma^2 =
// 0.005): the pair hypotheses' likelihood must not cancel. Two targets in
// two adjacent rows, both read 1.0: {a, b} explains both, and its log-
// likelihood is the sum of the two rows' gains plus the log of the landing
// probability that each lands in its own row (the dominant term), within
// the few nats the other outcomes add.
TEST(ExactPosterior, CloseReadingsDoNotCancel) {
  const GridGeometry grid{3, 1, 1.0};
  OccupancyParams model;
  model.location.radial_sigma_cells = 0.3;
  ExactPosterior exact(grid, model, exactParams(2, DetectionNoiseShape::kTruncated));
  const Measurement m = rowsMeasurement(grid, {0, Heading::kEast}, {1, 2}, {1.0, 1.0});
  const double gain1 = 1.0 / (2 * 0.005);  // (2y - 1) / (2 sigma^2) at l = 1: 100 nats
  const double gain2 = 1.0 / (2 * 0.02);   // at l = 2: 25 nats
  const double own1 = phi(0.5 / 0.3) - phi(-0.5 / 0.3);
  const double own2 = own1;
  const double pair = exact.logLikelihood(m, {1, 2});
  EXPECT_TRUE(std::isfinite(pair));
  EXPECT_NEAR(pair, gain1 + gain2 + std::log(own1 * own2), 0.05);
  exact.integrate(m);
  const Eigen::VectorXd p = exact.mean();
  EXPECT_GT(p[1], 0.999);
  EXPECT_GT(p[2], 0.999);
}

TEST(ExactPosterior, RefusesProblemsWhoseHypothesesDoNotFit) {
  EXPECT_EQ(exactHypothesisCount(64, 2, 1000000), 2081);  // 1 + 64 + 2016
  EXPECT_EQ(exactHypothesisCount(16, 3, 1000000), 697);   // 1 + 16 + 120 + 560
  EXPECT_EQ(exactHypothesisCount(256, 3, 1000000), -1);   // 2.8 million
  const GridGeometry big{64, 64, 1.0};
  try {
    ExactPosterior exact(big, OccupancyParams{}, exactParams(3, DetectionNoiseShape::kTruncated));
    FAIL() << "a 64x64 grid with 3 targets fitted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("64x64 grid with up to 3 targets has more than 4000000 hypotheses"),
              std::string::npos)
        << e.what();
  }
  EXPECT_NE(exactPosteriorFits(GridGeometry{4, 4, 1.0}, exactParams(0, DetectionNoiseShape::kTruncated)), "");
  EXPECT_NE(exactPosteriorFits(GridGeometry{4, 4, 1.0}, exactParams(5, DetectionNoiseShape::kTruncated)), "");
  EXPECT_EQ(exactPosteriorFits(GridGeometry{8, 8, 1.0}, exactParams(2, DetectionNoiseShape::kTruncated)), "");
}

// --- the posterior against simulated ground truth ---

// Worlds drawn from the model's own prior (independent cells with p = 0.1,
// at most K_max = 3 targets: redrawn otherwise) on 3x3, measured by the
// simulator (SimulatedSensor) from 4 random actions; the posterior
// marginals are then calibrated: over all cells of all worlds, the occupied
// count matches the sum of the predicted probabilities (within 4 SE of a
// sum of Bernoullis), and so it does within each probability decile with
// enough mass. Under each noise shape, with and without a report threshold.
TEST(ExactPosterior, MarginalsAreCalibratedAgainstSimulatedWorlds) {
  const GridGeometry grid{3, 3, 1.0};
  struct Case {
    DetectionNoiseShape shape;
    double threshold;
    double r_u;
  };
  for (const Case& c : {Case{DetectionNoiseShape::kTruncated, 0.0, 1.0}, Case{DetectionNoiseShape::kClipped, 0.0, 0.5},
                        Case{DetectionNoiseShape::kTruncated, 0.2, 1.0}}) {
    SensorModel sensor;
    sensor.target_detection = {0.08, 2.0};  // noisy enough that 4 measurements leave doubt
    sensor.empty_detection = {0.02, 2.0};
    sensor.location.radial_sigma_cells = c.r_u;
    sensor.noise_shape = c.shape;
    sensor.report_threshold = c.threshold;
    MethodParams params = methodParamsForSensor(sensor);
    params.occupancy.prior_probability = 0.1;
    params.exact.max_targets = 3;
    const ActionSet actions(grid, sensor.fov);
    Rng rng(2024);
    double predicted = 0.0, variance = 0.0;
    int occupied = 0;
    std::vector<double> bin_p(10, 0.0), bin_var(10, 0.0);
    std::vector<int> bin_hits(10, 0);
    for (int w = 0; w < 2000; ++w) {
      std::vector<int> targets;
      do {
        targets.clear();
        for (int cell = 0; cell < grid.cellCount(); ++cell) {
          if (rng.uniform() < 0.1) targets.push_back(cell);
        }
      } while (targets.size() > 3);
      const World world = World::fromTargets(grid, targets);
      const SimulatedSensor simulated(world, sensor);
      const auto exact = makeEstimator(InferenceMethod::kExact, grid, params);
      for (int t = 0; t < 4; ++t) exact->integrate(simulated.sense(randomAction(actions, rng), 0, t, rng));
      const Eigen::VectorXd p = exact->mean();
      for (int cell = 0; cell < grid.cellCount(); ++cell) {
        predicted += p[cell];
        variance += p[cell] * (1 - p[cell]);
        occupied += world.isTarget(cell);
        const int bin = std::min(9, static_cast<int>(p[cell] * 10));
        bin_p[bin] += p[cell];
        bin_var[bin] += p[cell] * (1 - p[cell]);
        bin_hits[bin] += world.isTarget(cell);
      }
    }
    const std::string label = std::string(toString(c.shape)) + " c " + std::to_string(c.threshold);
    EXPECT_NEAR(occupied, predicted, 4.0 * std::sqrt(variance)) << label;
    int checked = 0;
    for (int b = 0; b < 10; ++b) {
      if (bin_var[b] < 25.0) continue;  // too few uncertain cells to judge
      ++checked;
      EXPECT_NEAR(bin_hits[b], bin_p[b], 4.0 * std::sqrt(bin_var[b])) << label << " bin " << b;
    }
    EXPECT_GE(checked, 3) << label;
  }
}

// The occupancy filter's marginals against the exact posterior (K_max = 3,
// prior mass beyond 3 targets on 16 cells: 3e-4) on the same measurements:
// 4x4, k = 1 and 2, the paper's sensor at 0.005 and 0.01 l^2 with truncated
// noise, 20 worlds x 40 random measurements each. Measured (this build):
//   sigma^2     k  mean |p - p_exact|  median step's   steps with    largest
//                  per cell and step   max gap         max gap<=0.05 gap
//   0.005 l^2   1  0.0032              0.0009          80%           0.54
//   0.005 l^2   2  0.011               0.012           64%           0.97
//   0.01 l^2    1  0.0026              0.0025          81%           0.41
//   0.01 l^2    2  0.012               0.027           59%           0.99
// The stated tolerance: mean |p - p_exact| <= 0.02 and the median step's
// largest gap <= 0.05. It does NOT hold cell by cell at every step: in 13 to
// 18 of the 20 worlds some cell is off by more than 0.1 at some step, and with
// two targets up to 0.99 (the filter sure of a cell the exact posterior
// doubts, e.g. two cells on one line of sight that r_u = 1 confuses).
TEST(OccupancyFilterAgainstExact, MarginalsWithinTheStatedTolerance) {
  const GridGeometry grid{4, 4, 1.0};
  for (double coefficient : {0.005, 0.01}) {
    for (int k : {1, 2}) {
      SensorModel sensor;
      sensor.noise_shape = DetectionNoiseShape::kTruncated;
      sensor.target_detection.coefficient = sensor.empty_detection.coefficient = coefficient;
      MethodParams params = methodParamsForSensor(sensor);
      params.exact.max_targets = 3;
      const ActionSet actions(grid, sensor.fov);
      std::vector<double> step_max;
      double sum_abs = 0.0;
      int entries = 0;
      for (uint64_t seed = 1; seed <= 20; ++seed) {
        Rng rng(seed);
        const World world = World::random(grid, k, rng);
        const SimulatedSensor simulated(world, sensor);
        const auto exact = makeEstimator(InferenceMethod::kExact, grid, params);
        const auto filter = makeEstimator(InferenceMethod::kOccupancy, grid, params);
        for (int t = 0; t < 40; ++t) {
          const Measurement m = simulated.sense(randomAction(actions, rng), 0, t, rng);
          exact->integrate(m);
          filter->integrate(m);
          const Eigen::VectorXd gap = (exact->mean() - filter->mean()).cwiseAbs();
          step_max.push_back(gap.maxCoeff());
          sum_abs += gap.sum();
          entries += static_cast<int>(gap.size());
        }
      }
      std::sort(step_max.begin(), step_max.end());
      const std::string label = "sigma^2 " + std::to_string(coefficient) + " k " + std::to_string(k);
      EXPECT_LE(sum_abs / entries, 0.02) << label;
      EXPECT_LE(step_max[step_max.size() / 2], 0.05) << label;
    }
  }
}

}  // namespace
}  // namespace unik
