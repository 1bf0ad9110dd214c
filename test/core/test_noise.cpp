#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "unik_search/core/measurement.hpp"
#include "unik_search/core/sensor.hpp"

namespace unik {
namespace {

struct Moments {
  double mean = 0.0;
  double variance = 0.0;
};

template <typename Draw>
Moments moments(int n, Draw draw) {
  double sum = 0.0;
  double sum2 = 0.0;
  for (int i = 0; i < n; ++i) {
    const double v = draw();
    sum += v;
    sum2 += v * v;
  }
  const double mean = sum / n;
  return {mean, sum2 / n - mean * mean};
}

TEST(DetectionNoise, DefaultVarianceGrowsWithSquaredRange) {
  const DetectionNoiseModel model;
  EXPECT_DOUBLE_EQ(model.variance(1.0), 0.005);
  EXPECT_DOUBLE_EQ(model.variance(3.0), 0.045);
}

// One-sided half-normal: mean sigma sqrt(2/pi), variance sigma^2 (1 - 2/pi).
TEST(DetectionNoise, HalfNormalMomentsForEmptyAndTargetCells) {
  const DetectionNoiseModel model;
  Rng rng(11);
  const int n = 200000;
  for (double range : {1.0, 2.0, 3.0}) {
    const double sigma = std::sqrt(model.variance(range));
    const double mean = sigma * std::sqrt(2.0 / M_PI);
    const double variance = sigma * sigma * (1.0 - 2.0 / M_PI);
    const double tol = 5.0 * std::sqrt(variance / n);
    const Moments empty = moments(n, [&] { return noisyDetection(0.0, range, model, rng); });
    EXPECT_NEAR(empty.mean, mean, tol) << "range " << range;
    EXPECT_NEAR(empty.variance, variance, 0.02 * variance) << "range " << range;
    const Moments target = moments(n, [&] { return noisyDetection(1.0, range, model, rng); });
    EXPECT_NEAR(target.mean, 1.0 - mean, tol) << "range " << range;
    EXPECT_NEAR(target.variance, variance, 0.02 * variance) << "range " << range;
  }
}

TEST(DetectionNoise, StaysInUnitInterval) {
  const DetectionNoiseModel model{0.5, 2.0};  // large noise: clipping matters
  Rng rng(3);
  for (int i = 0; i < 10000; ++i) {
    const double y0 = noisyDetection(0.0, 5.0, model, rng);
    const double y1 = noisyDetection(1.0, 5.0, model, rng);
    ASSERT_GE(y0, 0.0);
    ASSERT_LE(y0, 1.0);
    ASSERT_GE(y1, 0.0);
    ASSERT_LE(y1, 1.0);
  }
}

// A target 3 cells east of the robot: the perceived range is N(3, 1), so it
// lands in the cell at dx = round(r) along the line of sight.
TEST(LocationNoise, PerceivedCellFrequenciesFollowTheRadialGaussian) {
  const GridGeometry grid{16, 16, 15.0};
  const int robot = grid.index(2, 8);
  const World world = World::fromTargets(grid, {grid.index(5, 8)});
  const SensingAction action{robot, Heading::kEast};
  const auto fov = fieldOfView(grid, action, FovParams{});
  Rng rng(5);
  std::map<int, int> landed;  // dx -> count, -1 for missed
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const auto xi = perceivedLabels(world, fov, action, LocationNoiseModel{1.0}, rng);
    int where = -1;
    for (size_t q = 0; q < fov.size(); ++q) {
      if (xi[q] > 0.5) where = grid.coord(fov[q].cell).x - 2;
    }
    landed[where]++;
  }
  auto phi = [](double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); };
  auto expect = [&](int dx, double p) {
    EXPECT_NEAR(landed[dx] / double(n), p, 5.0 * std::sqrt(p * (1 - p) / n)) << "dx " << dx;
  };
  expect(3, phi(0.5) - phi(-0.5));
  expect(2, phi(-0.5) - phi(-1.5));
  expect(4, phi(1.5) - phi(0.5));
  expect(1, phi(-1.5) - phi(-2.5));
  expect(5, phi(2.5) - phi(1.5));
  expect(-1, phi(-2.5) + 1.0 - phi(2.5));  // behind 0.5 or beyond 5.5 cells: missed
}

TEST(LocationNoise, ZeroNoiseLandsOnTheTrueCell) {
  const GridGeometry grid{8, 8, 15.0};
  const World world = World::fromTargets(grid, {grid.index(4, 6)});
  const SensingAction action{grid.index(3, 3), Heading::kNorth};
  const auto fov = fieldOfView(grid, action, FovParams{});
  Rng rng(1);
  const auto xi = perceivedLabels(world, fov, action, LocationNoiseModel{0.0}, rng);
  for (size_t q = 0; q < fov.size(); ++q) EXPECT_EQ(xi[q] > 0.5, fov[q].cell == grid.index(4, 6));
}

TEST(World, TargetsAreDistinctAndUniform) {
  const GridGeometry grid{4, 4, 1.0};
  Rng rng(9);
  std::vector<int> hits(16, 0);
  const int n = 40000;
  for (int i = 0; i < n; ++i) {
    const World w = World::random(grid, 3, rng);
    ASSERT_EQ(w.targets.size(), 3u);
    for (int t : w.targets) hits[t]++;
  }
  const double p = 3.0 / 16.0;
  for (int c = 0; c < 16; ++c) EXPECT_NEAR(hits[c] / double(n), p, 5 * std::sqrt(p * (1 - p) / n));
  EXPECT_THROW(World::random(grid, 17, rng), std::invalid_argument);
}

TEST(SimulatedSensor, MeasurementCarriesActionRowsAndRanges) {
  const GridGeometry grid{16, 16, 15.0};
  Rng rng(2);
  const World world = World::random(grid, 5, rng);
  const SimulatedSensor sensor(world, SensorModel{});
  const SensingAction action{grid.index(8, 8), Heading::kWest};
  const Measurement m = sensor.sense(action, 3, 42, rng);
  EXPECT_EQ(m.agent_id, 3);
  EXPECT_EQ(m.sequence, 42u);
  EXPECT_EQ(m.action, action);
  const auto fov = fieldOfView(grid, action, FovParams{});
  ASSERT_EQ(m.cells.size(), fov.size());
  for (size_t q = 0; q < fov.size(); ++q) {
    EXPECT_EQ(m.cells[q], fov[q].cell);
    EXPECT_DOUBLE_EQ(m.ranges[q], fov[q].range_cells);
  }
  EXPECT_TRUE(validateMeasurement(m, grid, 4, 23).ok());
}

TEST(MeasurementValidation, NamesEachDefect) {
  const GridGeometry grid{8, 8, 15.0};
  Measurement good;
  good.agent_id = 1;
  good.action = {grid.index(2, 2), Heading::kEast};
  good.cells = {grid.index(3, 2), grid.index(4, 2)};
  good.y = {0.1, 0.9};
  good.ranges = {1.0, 2.0};
  ASSERT_TRUE(validateMeasurement(good, grid, 2).ok());

  auto expect = [&](Measurement m, MeasurementError error) {
    const ValidationResult r = validateMeasurement(m, grid, 2, 23);
    EXPECT_EQ(r.error, error) << r.detail;
    EXPECT_FALSE(r.detail.empty());
  };
  Measurement m = good;
  m.agent_id = 2;
  expect(m, MeasurementError::kUnknownAgent);
  m = good;
  m.action.cell = 64;
  expect(m, MeasurementError::kBadAction);
  m = good;
  m.action.heading = static_cast<Heading>(7);
  expect(m, MeasurementError::kBadAction);
  m = good;
  m.cells.clear();
  m.y.clear();
  m.ranges.clear();
  expect(m, MeasurementError::kEmpty);
  m = good;
  m.y.pop_back();
  expect(m, MeasurementError::kLengthMismatch);
  m = good;
  m.cells[1] = -1;
  expect(m, MeasurementError::kCellOffGrid);
  m = good;
  m.cells[1] = m.cells[0];
  expect(m, MeasurementError::kDuplicateCell);
  m = good;
  m.y[0] = std::nan("");
  expect(m, MeasurementError::kNonFinite);
  m = good;
  m.ranges[1] = INFINITY;
  expect(m, MeasurementError::kNonFinite);
  m = good;
  m.y[1] = 1.5;
  expect(m, MeasurementError::kValueOutOfRange);
  m = good;
  m.ranges[0] = 0.0;
  expect(m, MeasurementError::kBadRange);
  // Visibility: none (every row seen) or one share in [0, 1] per row.
  m = good;
  m.visibility = {0.0, 1.0};
  EXPECT_TRUE(validateMeasurement(m, grid, 2).ok());
  m.visibility = {0.25, 0.5};
  EXPECT_TRUE(validateMeasurement(m, grid, 2).ok());
  m.visibility = {0.5};
  expect(m, MeasurementError::kLengthMismatch);
  m.visibility = {0.5, 0.5, 0.5};
  expect(m, MeasurementError::kLengthMismatch);
  m.visibility = {0.5, std::nan("")};
  expect(m, MeasurementError::kNonFinite);
  m.visibility = {INFINITY, 0.5};
  expect(m, MeasurementError::kNonFinite);
  m.visibility = {-0.1, 0.5};
  expect(m, MeasurementError::kValueOutOfRange);
  m.visibility = {0.5, 1.1};
  expect(m, MeasurementError::kValueOutOfRange);
  m = good;
  for (int i = 0; i < 30; ++i) {
    m.cells.push_back(10 + i);
    m.y.push_back(0.0);
    m.ranges.push_back(1.0);
  }
  expect(m, MeasurementError::kTooManyRows);
}

TEST(Rng, SameSeedSameStreamAndDerivedSeedsDiffer) {
  Rng a(123);
  Rng b(123);
  for (int i = 0; i < 100; ++i) ASSERT_EQ(a.normal(), b.normal());
  EXPECT_NE(deriveSeed(1, 2), deriveSeed(1, 3));
  EXPECT_NE(deriveSeed(1, 2, 0), deriveSeed(2, 2, 0));
  Rng c(77);
  const Moments m = moments(200000, [&] { return c.normal(); });
  EXPECT_NEAR(m.mean, 0.0, 0.012);
  EXPECT_NEAR(m.variance, 1.0, 0.015);
}

}  // namespace
}  // namespace unik
