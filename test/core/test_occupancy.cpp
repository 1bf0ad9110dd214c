#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "test_helpers.hpp"
#include "unik_search/core/calibration.hpp"
#include "unik_search/core/occupancy_planner.hpp"
#include "unik_search/core/operator_observation.hpp"
#include "unik_search/core/team_sim.hpp"

namespace unik {
namespace {

using test::rowsMeasurement;

// --- likelihood golden values (hand-computed) ---

TEST(OccupancyLikelihood, RowRatioGoldenValues) {
  OccupancyParams params;  // 0.005 l^2 for targets and empty cells
  // sigma^2(2) = 0.02: (2 * 0.9 - 1) / (2 * 0.02) = 20.
  EXPECT_NEAR(rowLogLikelihoodRatio(0.9, 2.0, params), 20.0, 1e-12);
  // y at the bounds is a density value: (2 - 1) / 0.01 = 100 and -100 at l = 1.
  EXPECT_NEAR(rowLogLikelihoodRatio(1.0, 1.0, params), 100.0, 1e-12);
  EXPECT_NEAR(rowLogLikelihoodRatio(0.0, 1.0, params), -100.0, 1e-12);
  // Empty cells 0.001 l^2: 0.5 ln(0.001 / 0.005) - 0.81 / 0.01 + 0.01 / 0.002
  // = -0.804719 - 81 + 5.
  params.empty_detection.coefficient = 0.001;
  EXPECT_NEAR(rowLogLikelihoodRatio(0.1, 1.0, params), -76.804719, 1e-6);
  EXPECT_NEAR(halfNormalLogDensity(0.0, 1.0), std::log(2.0 / std::sqrt(2.0 * M_PI)), 1e-15);
}

// A reading below the detector's report threshold c is censored: the row's
// ratio is the two labels' probability of reading below c, checked here
// against midpoint-rule integrals of the half-normal density of |n|: over
// (1 - c, 1 - c + 12 sigma) for a target (|n| > 1 reads 0 too), [0, c) for
// an empty cell.
TEST(OccupancyLikelihood, CensoredRowIsTheMassBelowTheThreshold) {
  OccupancyParams params;
  params.target_detection = {1.828647e-02, 3.271921};  // the camera calibration (config/sensor/camera.yaml)
  params.empty_detection = {4.126722e-03, 0.0};
  params.report_threshold = 0.2;
  for (double range : {1.0, 2.0, 3.0, 4.1, 5.0}) {
    const double vt = params.target_detection.variance(range);
    const double ve = params.empty_detection.variance(range);
    double below_if_target = 0.0, below_if_empty = 0.0;
    const int steps = 200000;
    const double c = params.report_threshold;
    const double ht = 12.0 * std::sqrt(vt) / steps, he = c / steps;
    for (int i = 0; i < steps; ++i) {
      below_if_target += ht * std::exp(halfNormalLogDensity(1.0 - c + (i + 0.5) * ht, vt));
      below_if_empty += he * std::exp(halfNormalLogDensity((i + 0.5) * he, ve));
    }
    const double expected = std::log(below_if_target) - std::log(below_if_empty);
    // Every reading below c says the same; at or above c the density is used.
    EXPECT_NEAR(rowLogLikelihoodRatio(0.0, range, params), expected, 1e-6 * std::max(1.0, std::abs(expected)))
        << "range " << range;
    EXPECT_EQ(rowLogLikelihoodRatio(0.19, range, params), rowLogLikelihoodRatio(0.0, range, params));
    EXPECT_EQ(rowLogLikelihoodRatio(0.2, range, params),
              halfNormalLogDensity(0.8, vt) - halfNormalLogDensity(0.2, ve));
  }
  // The far zero that ruled out real targets (docs/results.md): 28:1 for
  // "empty" at 4.1 cells read as a density, about 2:1 censored.
  OccupancyParams density = params;
  density.report_threshold = 0.0;
  EXPECT_LT(rowLogLikelihoodRatio(0.0, 4.1, density), std::log(1.0 / 25.0));
  EXPECT_NEAR(rowLogLikelihoodRatio(0.0, 4.1, params), std::log(0.55), 0.1);
  params.report_threshold = 1.0;
  EXPECT_NE(params.validate().find("report threshold"), std::string::npos);
}

TEST(OccupancyLikelihood, RadialLandingGoldenValues) {
  // On the x axis the ray spends [k - 1/2, k + 1/2] in cell k; r_u = 0.5:
  // own cell Phi(1) - Phi(-1) = 0.682689, neighbours Phi(-1) - Phi(-3) =
  // 0.157305, robot's cell [0, 0.5]: Phi(-3) - Phi(-4) = 0.001318.
  std::map<std::pair<int, int>, double> mass;
  for (const Landing& l : radialLanding(2, 0, 0.5)) mass[{l.dx, l.dy}] += l.probability;
  EXPECT_NEAR(mass[std::make_pair(2, 0)], 0.682689, 1e-6);
  EXPECT_NEAR(mass[std::make_pair(1, 0)], 0.157305, 1e-6);
  EXPECT_NEAR(mass[std::make_pair(3, 0)], 0.157305, 1e-6);
  EXPECT_NEAR(mass[std::make_pair(0, 0)], 0.001318, 1e-6);
  // Diagonal (1, 1): the ray crosses the cell's corners, +-sqrt(2)/2 around
  // its range: erf(1) = 0.842701 (the ray never enters (1, 0) or (0, 1)).
  mass.clear();
  for (const Landing& l : radialLanding(1, 1, 0.5)) mass[{l.dx, l.dy}] += l.probability;
  EXPECT_NEAR(mass[std::make_pair(1, 1)], 0.842701, 1e-6);
  EXPECT_EQ(mass.count(std::make_pair(1, 0)) + mass.count(std::make_pair(0, 1)), 0u);
  // No location noise: always the own cell.
  const std::vector<Landing> exact = radialLanding(3, -4, 0.0);
  ASSERT_EQ(exact.size(), 1u);
  EXPECT_EQ(exact[0].dx, 3);
  EXPECT_EQ(exact[0].dy, -4);
  EXPECT_EQ(exact[0].probability, 1.0);
}

TEST(OccupancyLikelihood, RadialLandingMatchesTheGroundTruthSampler) {
  // perceivedLabels() with one target at offset (3, 2) from the robot: the
  // landing frequencies of each FOV cell against radialLanding().
  const GridGeometry grid{12, 12, 15.0};
  const SensingAction action{grid.index(2, 3), Heading::kEast};
  const std::vector<FovCell> fov = fieldOfView(grid, action, FovParams{});
  const int target = grid.index(5, 5);
  const World world = World::fromTargets(grid, {target});
  const LocationNoiseModel location{0.8};
  Rng rng(5);
  const int n = 200000;
  std::vector<int> hits(fov.size(), 0);
  for (int i = 0; i < n; ++i) {
    const std::vector<double> xi = perceivedLabels(world, fov, action, location, rng);
    for (size_t q = 0; q < fov.size(); ++q) hits[q] += xi[q] > 0.5;
  }
  std::map<int, double> predicted;
  for (const Landing& l : radialLanding(3, 2, 0.8)) predicted[grid.index(2 + l.dx, 3 + l.dy)] += l.probability;
  for (size_t q = 0; q < fov.size(); ++q) {
    const double p = predicted.count(fov[q].cell) ? predicted[fov[q].cell] : 0.0;
    const double se = std::sqrt(std::max(p * (1 - p), 1e-6) / n);
    EXPECT_NEAR(hits[q] / double(n), p, 5 * se + 1e-4) << "cell " << fov[q].cell;
  }
}

TEST(OccupancyFilter, SingleRowUpdateGoldenValue) {
  // One row at range 2, nothing else in the measurement: a target there is
  // perceived in its own cell with rho = 0.682689 (else lands off the rows,
  // missed), so the log-odds increment is log((1 - rho) + rho e^15) with
  // lambda = exp((1.6 - 1) / 0.04) = e^15: 15 + log(0.682689 + 0.317311 e^-15)
  // = 14.618285.
  const GridGeometry grid{5, 1, 15.0};
  OccupancyParams params;
  params.location.radial_sigma_cells = 0.5;
  OccupancyFilter filter(grid, params);
  const Measurement m = rowsMeasurement(grid, {0, Heading::kEast}, {2}, {0.8});
  ASSERT_EQ(filter.logOddsIncrements(m).size(), 1u);
  EXPECT_NEAR(filter.logOddsIncrements(m)[0], 14.618285, 1e-6);
  filter.integrate(m);
  const double prior = std::log(0.02 / 0.98);
  EXPECT_NEAR(filter.logOdds()[2], prior + 14.618285, 1e-6);
  EXPECT_NEAR(filter.mean()[2], 1.0 / (1.0 + std::exp(-filter.logOdds()[2])), 1e-15);
  EXPECT_NEAR(filter.varianceDiagonal()[2], filter.mean()[2] * (1 - filter.mean()[2]), 1e-15);
  EXPECT_NEAR(filter.mean()[1], 0.02, 1e-15);  // not in view: unchanged
  EXPECT_EQ(filter.measurementsIntegrated(), 1);
}

// --- against exact Bayes by enumerating every world ---

// log p(y | beta) - log p(y | no target) under the generative model: each
// target in view lands in one row (or is missed) independently, a row reads
// a target if any lands there.
double exactLogLikelihood(const GridGeometry& grid, const Measurement& m, unsigned world, const OccupancyParams& params) {
  const CellCoord o = grid.coord(m.action.cell);
  std::vector<std::vector<std::pair<int, double>>> outcomes;  // per target in view: (row or -1, probability)
  for (size_t r = 0; r < m.cells.size(); ++r) {
    if (!(world >> m.cells[r] & 1u)) continue;
    const CellCoord c = grid.coord(m.cells[r]);
    std::vector<std::pair<int, double>> out;
    double in_view = 0.0;
    for (const Landing& l : radialLanding(c.x - o.x, c.y - o.y, params.location.radial_sigma_cells)) {
      for (size_t j = 0; j < m.cells.size(); ++j) {
        const CellCoord cj = grid.coord(m.cells[j]);
        if (cj.x - o.x == l.dx && cj.y - o.y == l.dy) {
          out.push_back({static_cast<int>(j), l.probability});
          in_view += l.probability;
        }
      }
    }
    out.push_back({-1, 1.0 - in_view});
    outcomes.push_back(out);
  }
  double total = 0.0;
  std::vector<int> choice(outcomes.size(), 0);
  while (true) {
    double probability = 1.0;
    std::vector<bool> occupied(m.cells.size(), false);
    for (size_t t = 0; t < outcomes.size(); ++t) {
      probability *= outcomes[t][choice[t]].second;
      if (outcomes[t][choice[t]].first >= 0) occupied[outcomes[t][choice[t]].first] = true;
    }
    double log_ratio = 0.0;
    for (size_t j = 0; j < m.cells.size(); ++j) {
      if (occupied[j]) log_ratio += rowLogLikelihoodRatio(m.y[j], m.ranges[j], params);
    }
    total += probability * std::exp(log_ratio);
    size_t t = 0;
    for (; t < outcomes.size(); ++t) {
      if (++choice[t] < static_cast<int>(outcomes[t].size())) break;
      choice[t] = 0;
    }
    if (t == outcomes.size()) break;
  }
  return std::log(total);
}

Eigen::VectorXd exactMarginals(const GridGeometry& grid, const std::vector<Measurement>& ms, const OccupancyParams& params) {
  const int cells = grid.cellCount();
  std::vector<double> log_post(1u << cells);
  double max_log = -INFINITY;
  for (unsigned w = 0; w < (1u << cells); ++w) {
    const int k = __builtin_popcount(w);
    double lp = k * std::log(params.prior_probability) + (cells - k) * std::log1p(-params.prior_probability);
    for (const Measurement& m : ms) lp += exactLogLikelihood(grid, m, w, params);
    log_post[w] = lp;
    max_log = std::max(max_log, lp);
  }
  Eigen::VectorXd marginal = Eigen::VectorXd::Zero(cells);
  double z = 0.0;
  for (unsigned w = 0; w < (1u << cells); ++w) {
    const double weight = std::exp(log_post[w] - max_log);
    z += weight;
    for (int i = 0; i < cells; ++i) {
      if (w >> i & 1u) marginal[i] += weight;
    }
  }
  return marginal / z;
}

struct EnumerationCase {
  double radial_sigma;
  double prior;
  int measurements;
};

// |filter - exact| over the cells of every seed, for measurements simulated
// from worlds drawn from the prior, on a 3x3 grid (2^9 worlds).
struct EnumerationError {
  double worst = 0.0;
  double mean = 0.0;
  double above_0_1 = 0.0;       // fraction of cells off by more than 0.1
  double decision_agree = 0.0;  // fraction with the same side of 0.5 as exact Bayes
};

EnumerationError enumerationError(const EnumerationCase& c, int seeds) {
  const GridGeometry grid{3, 3, 15.0};
  const ActionSet actions(grid, FovParams{});
  OccupancyParams params;
  params.prior_probability = c.prior;
  params.location.radial_sigma_cells = c.radial_sigma;
  SensorModel sensor_model;
  sensor_model.location.radial_sigma_cells = c.radial_sigma;
  EnumerationError e;
  int count = 0;
  for (int seed = 0; seed < seeds; ++seed) {
    Rng rng(deriveSeed(99, seed));
    std::vector<int> targets;
    for (int i = 0; i < grid.cellCount(); ++i) {
      if (rng.uniform() < c.prior) targets.push_back(i);
    }
    const SimulatedSensor sensor(World::fromTargets(grid, targets), sensor_model);
    OccupancyFilter filter(grid, params);
    std::vector<Measurement> ms;
    for (int t = 0; t < c.measurements; ++t) {
      ms.push_back(sensor.sense(randomAction(actions, rng), 0, t, rng));
      filter.integrate(ms.back());
    }
    const Eigen::VectorXd exact = exactMarginals(grid, ms, params);
    for (int i = 0; i < grid.cellCount(); ++i) {
      const double error = std::abs(filter.mean()[i] - exact[i]);
      e.worst = std::max(e.worst, error);
      e.mean += error;
      e.above_0_1 += error > 0.1;
      e.decision_agree += (filter.mean()[i] >= 0.5) == (exact[i] >= 0.5);
      ++count;
    }
  }
  e.mean /= count;
  e.above_0_1 /= count;
  e.decision_agree /= count;
  std::cout << "[ r_u " << c.radial_sigma << ", prior " << c.prior << ", " << c.measurements << " measurements, "
            << seeds << " worlds ] |p - p_exact|: worst " << e.worst << ", mean " << e.mean << ", > 0.1 in "
            << 100 * e.above_0_1 << "% of cells; same decision as exact in " << 100 * e.decision_agree << "%\n";
  return e;
}

TEST(OccupancyFilter, ExactWithoutLocationNoise) {
  // r_u = 0: each cell's evidence is its own row's; the filter is exact Bayes.
  EXPECT_LT(enumerationError({0.0, 0.2, 4}, 10).worst, 1e-9);
}

// Tolerances below are the measured errors (docs/occupancy.md) with about
// 1.5x headroom: they catch a regression of the approximation, not noise
// (the worlds and measurements are fixed by the seeds).
TEST(OccupancyFilter, OneMeasurementNearExactBayes) {
  // One measurement from the factorized prior: the only approximation is the
  // rows' independent (noisy-OR) occupancy from the other cells.
  const EnumerationError dense = enumerationError({0.5, 0.2, 1}, 40);
  EXPECT_LT(dense.worst, 0.11);
  EXPECT_LT(dense.mean, 0.003);
  const EnumerationError sparse = enumerationError({0.5, 0.02, 1}, 40);
  EXPECT_LT(sparse.worst, 0.02);
}

TEST(OccupancyFilter, SeveralMeasurementsNearExactBayes) {
  // Several measurements add the projection onto independent cells (ADF).
  struct Bound {
    EnumerationCase c;
    double mean;
    double above_0_1;
    double decision_agree;
  };
  for (const Bound& b : {Bound{{0.5, 0.02, 6}, 0.003, 0.01, 0.99}, Bound{{0.5, 0.2, 6}, 0.025, 0.07, 0.95},
                         Bound{{1.0, 0.2, 6}, 0.045, 0.15, 0.93}}) {
    const EnumerationError e = enumerationError(b.c, 30);
    EXPECT_LT(e.mean, b.mean) << "r_u " << b.c.radial_sigma << " prior " << b.c.prior;
    EXPECT_LT(e.above_0_1, b.above_0_1) << "r_u " << b.c.radial_sigma << " prior " << b.c.prior;
    EXPECT_GT(e.decision_agree, b.decision_agree) << "r_u " << b.c.radial_sigma << " prior " << b.c.prior;
  }
}

// --- calibration ---

// Three robots' measurements and an operator observation, in canonical order
// and shuffled: the same log-odds bit for bit, and a late arrival is rolled
// back to exactly what the filter held before it.
TEST(OccupancyFilter, AnyArrivalOrderGivesTheSameLogOdds) {
  const GridGeometry grid{10, 10, 15.0};
  Rng world_rng(3);
  const World world = World::random(grid, 3, world_rng);
  SensorModel sensor_model;
  sensor_model.location.radial_sigma_cells = 0.5;  // couples cells: the order matters
  const SimulatedSensor sensor(world, sensor_model);
  const ActionSet actions(grid, sensor_model.fov);
  OccupancyParams params;
  params.location.radial_sigma_cells = 0.5;
  Rng rng(4);
  std::vector<Measurement> canonical;
  for (uint64_t seq = 0; seq < 15; ++seq) {
    for (int agent = 0; agent < 3; ++agent) canonical.push_back(sensor.sense(randomAction(actions, rng), agent, seq, rng));
    if (seq == 6) canonical.push_back(operatorObservation(1, 6, world.targets[0], true, 0.95));
  }
  std::sort(canonical.begin(), canonical.end(), canonicallyBefore);  // the operator's between robots 1 and 2

  OccupancyFilter in_order(grid, params);
  for (const Measurement& m : canonical) in_order.integrate(m);
  EXPECT_EQ(in_order.measurementsReintegrated(), 0);

  double unordered_difference = 0.0;
  for (uint64_t shuffle_seed = 1; shuffle_seed <= 4; ++shuffle_seed) {
    std::vector<Measurement> shuffled = canonical;
    Rng shuffle_rng(shuffle_seed);
    for (size_t i = shuffled.size() - 1; i > 0; --i) {
      std::swap(shuffled[i], shuffled[shuffle_rng.uniformInt(i + 1)]);
    }
    OccupancyFilter filter(grid, params);
    for (const Measurement& m : shuffled) filter.integrate(m);
    EXPECT_GT(filter.measurementsReintegrated(), 0) << "shuffle " << shuffle_seed;
    EXPECT_EQ(filter.measurementsIntegrated(), static_cast<int>(canonical.size()));
    for (int i = 0; i < grid.cellCount(); ++i) {
      ASSERT_EQ(filter.logOdds()[i], in_order.logOdds()[i]) << "shuffle " << shuffle_seed << ", cell " << i;
    }
    // What the filter gave before the canonical order: the measurements in
    // arrival order (relabelled so that arrival order is canonical).
    OccupancyFilter arrival_order(grid, params);
    for (size_t i = 0; i < shuffled.size(); ++i) {
      Measurement m = shuffled[i];
      m.sequence = i;  // sorts in arrival order
      m.agent_id = 0;
      arrival_order.integrate(m);
    }
    unordered_difference = std::max(unordered_difference, (arrival_order.mean() - in_order.mean()).cwiseAbs().maxCoeff());
  }
  // Measured 2.5e-4 in probability: far beyond the 1e-12 that robots holding
  // the same measurements may differ by (test_field_test.py).
  EXPECT_GT(unordered_difference, 1e-6) << "the order matters for this filter, so the test can fail";

  // One early measurement arriving last: rolled back and redone exactly.
  OccupancyFilter late(grid, params);
  for (size_t i = 0; i < canonical.size(); ++i) {
    if (i != 2) late.integrate(canonical[i]);
  }
  late.integrate(canonical[2]);
  EXPECT_EQ(late.measurementsReintegrated(), static_cast<long long>(canonical.size() - 3));
  for (int i = 0; i < grid.cellCount(); ++i) ASSERT_EQ(late.logOdds()[i], in_order.logOdds()[i]) << "cell " << i;
}

TEST(OccupancyFilter, CalibratedOverManyTrials) {
  ReliabilitySpec spec;
  spec.grid = GridGeometry{8, 8, 15.0};
  spec.sensor.location.radial_sigma_cells = 0.5;
  spec.filter.location.radial_sigma_cells = 0.5;
  spec.filter.prior_probability = 0.05;
  spec.trials = 3000;
  spec.max_measurements = 40;
  const std::vector<ReliabilityBin> bins = occupancyReliability(spec);
  for (const ReliabilityBin& b : bins) {
    std::cout << "[" << b.lower << ", " << b.upper << "): " << b.cells << " cells, mean p " << b.meanProbability()
              << ", frequency " << b.frequency() << " +- " << b.standardError() << "\n";
  }
  // Cells given 0.8-0.9 hold a target 80-90% of the time (3 standard errors).
  const ReliabilityBin& high = bins[8];
  ASSERT_GT(high.cells, 100);
  EXPECT_GE(high.frequency(), 0.8 - 3 * high.standardError());
  EXPECT_LE(high.frequency(), 0.9 + 3 * high.standardError());
  // Every well-populated bin: frequency within 3 s.e. + 0.03 of its mean p.
  for (const ReliabilityBin& b : bins) {
    if (b.cells < 200) continue;
    EXPECT_NEAR(b.frequency(), b.meanProbability(), 3 * b.standardError() + 0.03) << "bin " << b.lower;
  }
}

// The camera's detector reports nothing below 0.2 and its targets fade with
// range: with the censored likelihood the filter stays calibrated; reading
// the reported zeros as density values (threshold 0) it is not.
TEST(OccupancyFilter, CalibratedUnderACensoringDetector) {
  ReliabilitySpec spec;
  spec.grid = GridGeometry{8, 8, 15.0};
  spec.sensor.target_detection = {1.828647e-02, 3.271921};
  spec.sensor.empty_detection = {4.126722e-03, 0.0};
  spec.sensor.location.radial_sigma_cells = 0.5;
  spec.sensor.report_threshold = 0.2;
  spec.filter.target_detection = spec.sensor.target_detection;
  spec.filter.empty_detection = spec.sensor.empty_detection;
  spec.filter.location.radial_sigma_cells = 0.5;
  spec.filter.prior_probability = 0.05;
  spec.filter.report_threshold = 0.2;
  spec.trials = 3000;
  spec.max_measurements = 40;
  auto worst = [](const std::vector<ReliabilityBin>& bins) {
    double excess = 0.0;  // largest |frequency - mean p| beyond 3 s.e., over bins with >= 200 cells
    for (const ReliabilityBin& b : bins) {
      if (b.cells < 200) continue;
      excess = std::max(excess, std::abs(b.frequency() - b.meanProbability()) - 3 * b.standardError());
    }
    return excess;
  };
  auto print = [](const char* label, const std::vector<ReliabilityBin>& bins) {
    for (const ReliabilityBin& b : bins) {
      std::cout << label << " [" << b.lower << ", " << b.upper << "): " << b.cells << " cells, mean p "
                << b.meanProbability() << ", frequency " << b.frequency() << " +- " << b.standardError() << "\n";
    }
  };
  const std::vector<ReliabilityBin> censored = occupancyReliability(spec);
  print("censored", censored);
  EXPECT_LT(worst(censored), 0.03);
  spec.filter.report_threshold = 0.0;
  const std::vector<ReliabilityBin> density = occupancyReliability(spec);
  print("density", density);
  // The cells called almost surely empty (p < 0.1, 97% of them): censored,
  // they hold targets as often as it says; read as densities, far zeros say
  // "empty" at up to 34:1 and they hold targets 1.8x as often as it says
  // (measured: 0.0116 +- 0.0002 against a mean p of 0.0064).
  const ReliabilityBin& low = censored[0];
  EXPECT_NEAR(low.frequency(), low.meanProbability(), 3 * low.standardError());
  EXPECT_GT(density[0].frequency(), 1.5 * density[0].meanProbability());
  EXPECT_GT(density[0].frequency() - density[0].meanProbability(), 10 * density[0].standardError());
}

// --- the planner ---

TEST(OccupancyPlanner, RowGainMatchesMonteCarlo) {
  // Simulate the look-ahead: the drawn label, a reading from the planner's
  // model, the evidence log((1 - rho) + rho lambda(y)), the change of the
  // label's log-probability.
  OccupancyParams model;
  model.location.radial_sigma_cells = 0.5;
  model.empty_detection.coefficient = 0.002;  // separate sigma^2 for empty cells
  Rng rng(11);
  for (double log_odds : {-3.9, -1.0, 0.0, 2.0}) {
    for (bool target : {false, true}) {
      for (double range : {1.0, 3.0, 5.0}) {
        const double rho = 0.68;
        const double analytic = OccupancyThompsonPlanner::rowGainQuadrature(log_odds, target, range, rho, model);
        const int n = 100000;
        double sum = 0.0;
        double sum2 = 0.0;
        const double sign = target ? 1.0 : -1.0;
        const double before = -std::log1p(std::exp(-sign * log_odds));
        for (int i = 0; i < n; ++i) {
          const bool perceived = target && rng.uniform() < rho;
          const double sigma2 = perceived ? model.target_detection.variance(range) : model.empty_detection.variance(range);
          const double mag = std::abs(rng.normal()) * std::sqrt(sigma2);
          const double y = std::clamp(perceived ? 1.0 - mag : mag, 0.0, 1.0);
          const double a = rowLogLikelihoodRatio(y, range, model);
          const double evidence = std::log((1 - rho) + rho * std::exp(a));
          const double x = sign * (log_odds + evidence);
          const double after = x > 0 ? -std::log1p(std::exp(-x)) : x - std::log1p(std::exp(x));
          sum += after - before;
          sum2 += (after - before) * (after - before);
        }
        const double mean = sum / n;
        const double se = std::sqrt(std::max(sum2 / n - mean * mean, 0.0) / n);
        EXPECT_NEAR(analytic, mean, 4 * se + 1e-4) << "l " << log_odds << " target " << target << " range " << range;
      }
    }
  }
}

TEST(OccupancyPlanner, ActionGainIsTheSumOfItsRowsGains) {
  const GridGeometry grid{9, 7, 15.0};
  const ActionSet actions(grid, FovParams{});
  OccupancyParams model;
  model.location.radial_sigma_cells = 0.5;
  const OccupancyThompsonPlanner planner(actions, model, OccupancyTsParams{});
  OccupancyFilter filter(grid, model);
  Rng rng(3);
  const SimulatedSensor sensor(World::fromTargets(grid, {10, 30}), SensorModel{});
  for (int t = 0; t < 15; ++t) filter.integrate(sensor.sense(randomAction(actions, rng), 0, t, rng));
  const std::vector<unsigned char> world = OccupancyThompsonPlanner::sampleWorld(filter, rng);
  const std::vector<double> gains = planner.gains(filter, world);
  int clipped = 0;
  for (size_t i = 0; i < actions.feasibleIds().size(); ++i) {
    const SensingAction a = SensingAction::fromId(actions.feasibleIds()[i]);
    const CellCoord o = grid.coord(a.cell);
    double expected = 0.0;
    for (const FovCell& row : actions.fov(actions.feasibleIds()[i])) {
      const CellCoord c = grid.coord(row.cell);
      expected += planner.rowGain(filter.logOdds()[row.cell], world[row.cell] != 0, c.x - o.x, c.y - o.y);
      // The table at the cell's log-odds vs the quadrature at the bin centre.
    }
    clipped += actions.fov(actions.feasibleIds()[i]).size() < 23;
    EXPECT_NEAR(gains[i], expected, 1e-9) << "action " << actions.feasibleIds()[i];
  }
  EXPECT_GT(clipped, 0);
  // The table against the quadrature at an exact bin centre (step 0.2).
  const double rho = OccupancyThompsonPlanner::ownCellProbability(2, 1, 0.5);
  EXPECT_NEAR(planner.rowGain(-1.0, true, 2, 1),
              OccupancyThompsonPlanner::rowGainQuadrature(-1.0, true, std::hypot(2.0, 1.0), rho, model), 1e-12);
}

// The planner's per-row look-ahead against the full model: for a drawn
// world, simulate the measurement with the ground-truth sensor (every
// target's landing, every row) and apply the filter's own update; average
// the change of the drawn labels' log-probability. The analytic score drops
// landings into other rows and the coupling, so it is checked by correlation
// across actions and by the value of its choice (docs/occupancy.md), not
// equality.
TEST(OccupancyPlanner, ScoreTracksTheFullModelMonteCarlo) {
  const GridGeometry grid{8, 8, 15.0};
  const ActionSet actions(grid, FovParams{});
  OccupancyParams model;
  model.location.radial_sigma_cells = 0.5;
  SensorModel truth;
  truth.location.radial_sigma_cells = 0.5;
  const OccupancyThompsonPlanner planner(actions, model, OccupancyTsParams{});
  double choice_ratio_sum = 0.0;
  const std::vector<uint64_t> seeds{21, 22, 23, 24};
  for (uint64_t seed : seeds) {
  OccupancyFilter filter(grid, model);
  Rng rng(seed);
  {
    const SimulatedSensor warm(World::fromTargets(grid, {12, 45}), truth);
    for (int t = 0; t < 12; ++t) filter.integrate(warm.sense(randomAction(actions, rng), 0, t, rng));
  }
  const std::vector<unsigned char> drawn = OccupancyThompsonPlanner::sampleWorld(filter, rng);
  std::vector<int> drawn_targets;
  for (int i = 0; i < grid.cellCount(); ++i) {
    if (drawn[i]) drawn_targets.push_back(i);
  }
  const SimulatedSensor sensor(World::fromTargets(grid, drawn_targets), truth);
  const std::vector<double> analytic = planner.gains(filter, drawn);
  auto logLogistic = [](double x) { return x > 0 ? -std::log1p(std::exp(-x)) : x - std::log1p(std::exp(x)); };
  std::vector<double> a;
  std::vector<double> mc;
  for (size_t i = 0; i < actions.feasibleIds().size(); i += 5) {
    const SensingAction action = SensingAction::fromId(actions.feasibleIds()[i]);
    double sum = 0.0;
    const int n = 300;
    for (int k = 0; k < n; ++k) {
      const Measurement m = sensor.sense(action, 0, 0, rng);
      const std::vector<double> inc = filter.logOddsIncrements(m);
      for (size_t r = 0; r < m.cells.size(); ++r) {
        const double sign = drawn[m.cells[r]] ? 1.0 : -1.0;
        const double l = filter.logOdds()[m.cells[r]];
        sum += logLogistic(sign * (l + inc[r])) - logLogistic(sign * l);
      }
    }
    a.push_back(analytic[i]);
    mc.push_back(sum / n);
  }
  auto pearson = [](const std::vector<double>& x, const std::vector<double>& y) {
    const double n = static_cast<double>(x.size());
    double mx = 0, my = 0;
    for (size_t i = 0; i < x.size(); ++i) {
      mx += x[i] / n;
      my += y[i] / n;
    }
    double sxy = 0, sxx = 0, syy = 0;
    for (size_t i = 0; i < x.size(); ++i) {
      sxy += (x[i] - mx) * (y[i] - my);
      sxx += (x[i] - mx) * (x[i] - mx);
      syy += (y[i] - my) * (y[i] - my);
    }
    return sxy / std::sqrt(sxx * syy);
  };
  // The best action by the analytic score is near the best by Monte Carlo.
  const size_t best_analytic = std::max_element(a.begin(), a.end()) - a.begin();
  const double best_mc = *std::max_element(mc.begin(), mc.end());
  const double r = pearson(a, mc);
  std::cout << "[ " << a.size() << " actions, " << drawn_targets.size() << " drawn targets ] correlation " << r
            << "; Monte-Carlo gain of the analytic choice " << mc[best_analytic] << " of the best " << best_mc << "\n";
  // Measured: 0.98, 0.85, 0.94, 0.93.
  EXPECT_GT(r, 0.8) << "seed " << seed;
  choice_ratio_sum += mc[best_analytic] / best_mc;
  }
  // Measured: the analytic choice gets 1.00, 0.43, 0.73, 0.88 of the best
  // Monte-Carlo gain (mean 0.76): landings in a neighbouring row, which the
  // per-row model counts as a miss, still inform the filter.
  EXPECT_GT(choice_ratio_sum / seeds.size(), 0.6);
}

TEST(OccupancyPlanner, LooksWhereTheBeliefIsUncertain) {
  // Everything known empty except one cell at p = 0.5: every decision must
  // cover that cell.
  const GridGeometry grid{12, 12, 15.0};
  const ActionSet actions(grid, FovParams{});
  OccupancyParams model;
  const OccupancyThompsonPlanner planner(actions, model, OccupancyTsParams{});
  OccupancyFilter filter(grid, model);
  // Ten close-range empty readings of every cell, then one ambiguous cell.
  for (int id : actions.feasibleIds()) {
    const std::vector<FovCell>& fov = actions.fov(id);
    Measurement m;
    m.action = SensingAction::fromId(id);
    for (const FovCell& row : fov) {
      m.cells.push_back(row.cell);
      m.ranges.push_back(row.range_cells);
      m.y.push_back(0.0);
    }
    filter.integrate(m);
  }
  const int uncertain = grid.index(7, 4);
  Measurement m = rowsMeasurement(grid, {grid.index(7, 2), Heading::kNorth}, {uncertain}, {0.5});
  // Raise that cell to log-odds ~0 with readings tuned by the likelihood.
  while (filter.logOdds()[uncertain] < -0.1) {
    m.y[0] = 0.5 + 0.02;
    filter.integrate(m);
  }
  ASSERT_NEAR(filter.mean()[uncertain], 0.5, 0.1);
  Rng rng(4);
  for (int trial = 0; trial < 20; ++trial) {
    const Decision d = planner.decide(filter, grid.index(0, 0), rng);
    bool covers = false;
    for (const FovCell& row : actions.fov(d.action.id())) covers = covers || row.cell == uncertain;
    EXPECT_TRUE(covers) << "trial " << trial;
  }
}

// --- end to end ---

TEST(OccupancySearch, RecoversWithRandomAndThompsonActions) {
  const GridGeometry grid{16, 16, 15.0};
  MethodParams params;
  params.occupancy.location.radial_sigma_cells = 0.5;
  SensorModel sensor;
  sensor.location.radial_sigma_cells = 0.5;
  TeamParams team;
  team.max_measurements = 1500;
  team.stop_at_recovery = true;
  int random_total = 0;
  int thompson_total = 0;
  for (int trial = 0; trial < 6; ++trial) {
    Rng rng(deriveSeed(123, trial));
    const World world = World::random(grid, 5, rng);
    const TrialTrace random = runRandomPolicyTrial(world, sensor, {InferenceMethod::kOccupancy}, params, team, trial)[0];
    const TrialTrace thompson = runThompsonTrial(world, sensor, InferenceMethod::kOccupancy, params, team, trial);
    ASSERT_GT(random.firstRecovery(), 0) << "trial " << trial;
    ASSERT_GT(thompson.firstRecovery(), 0) << "trial " << trial;
    random_total += random.firstRecovery();
    thompson_total += thompson.firstRecovery();
  }
  EXPECT_LT(thompson_total, random_total);
}

TEST(OccupancySearch, SupportRules) {
  const GridGeometry grid{4, 1, 15.0};
  OccupancyParams params;
  OccupancyFilter filter(grid, params);
  // Cell 1: strong detection (p -> 1); cell 2: weak evidence (p ~ 0.3 < 0.5 but > max / 2).
  filter.integrate(rowsMeasurement(grid, {0, Heading::kEast}, {1}, {1.0}));
  Measurement weak = rowsMeasurement(grid, {0, Heading::kEast}, {2}, {0.5});
  while (filter.mean()[2] < 0.3) {
    weak.y[0] = 0.53;
    filter.integrate(weak);
  }
  ASSERT_LT(filter.mean()[2], 0.5);
  EXPECT_EQ(filter.support(), (std::vector<int>{1}));
  EXPECT_TRUE(fullRecovery(filter, {1}));
  params.support_rule = SupportRule::kMaxHalf;
  OccupancyFilter max_half(grid, params);
  max_half.integrate(rowsMeasurement(grid, {0, Heading::kEast}, {1}, {1.0}));
  for (int i = 0; i < filter.measurementsIntegrated() - 1; ++i) max_half.integrate(weak);
  EXPECT_EQ(max_half.support(), estimatedSupport(max_half.mean()));
}

TEST(OccupancySearch, RejectsBadParameters) {
  OccupancyParams params;
  params.prior_probability = 1.0;
  EXPECT_NE(params.validate().find("prior probability"), std::string::npos);
  EXPECT_THROW(OccupancyFilter(GridGeometry{}, params), std::invalid_argument);
  params = OccupancyParams{};
  params.empty_detection.coefficient = -1.0;
  EXPECT_NE(params.validate().find("detection noise coefficient"), std::string::npos);
  InferenceMethod method;
  ASSERT_TRUE(parseInferenceMethod("occupancy", &method));
  EXPECT_EQ(method, InferenceMethod::kOccupancy);
  EXPECT_STREQ(toString(method), "occupancy");
  SupportRule rule;
  EXPECT_FALSE(parseSupportRule("half", &rule));
}

}  // namespace
}  // namespace unik
