// Visibility-aware sensing (Measurement::visibility): a target hidden behind
// an occluder keeps its prior in every method however often it is looked
// past, and is found from the view that sees it; a partly seen row against
// brute-force enumeration of the visibility model written apart from the
// filters (golden values beside each case); the Gaussian filters'
// moment-matched row against the closed form; v = 1 is the old result bit
// for bit; bad visibility integrates nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "test_measurements.hpp"
#include "tiny_models.hpp"
#include "unik_search/core/measurement_ledger.hpp"
#include "unik_search/core/search_method.hpp"
#include "unik_search/core/nats.hpp"
#include "unik_search/core/unik.hpp"

namespace unik {
namespace {

using test::exactParams;
using test::rowsMeasurement;
using test::tinyModel;

Measurement withVisibility(Measurement m, std::vector<double> visibility, uint64_t sequence = 0) {
  m.visibility = std::move(visibility);
  m.sequence = sequence;
  return m;
}

// A 4x1 strip (cells 0 1 2 3) under the paper's sensor; the exact posterior
// holds all 16 configurations (K_max = 4 = M).
class EveryMethodVisibility : public ::testing::TestWithParam<InferenceMethod> {
 protected:
  std::unique_ptr<Estimator> stripEstimator() const {
    MethodParams params = methodParamsForSensor(SensorModel{});
    params.exact.max_targets = 4;
    return makeEstimator(GetParam(), grid, params);
  }
  const GridGeometry grid{4, 1, 15.0};
};

// A target in cell 2 of the strip. From cell 0 looking east
// the robot sees cell 1 (a trunk stands there), not cell 2 behind it (v = 0)
// and a third of cell 3 (v = 0.3); every row reads as an empty cell. Fifty
// such views leave cell 2's belief (mean and variance) where a fresh
// estimator holds it, within 1e-12, in every method. From cell 3 looking
// west the robot sees cell 2 (a detection, 0.95) and cells 1, 0 (empty):
// three such views and every method reports exactly {2}. The exact
// posterior's cells are independent a priori (no truncation at K_max), so
// the hidden cell's marginal is its prior exactly.
TEST_P(EveryMethodVisibility, AHiddenTargetKeepsItsPriorAndIsFoundFromTheViewThatSeesIt) {
  const InferenceMethod method = GetParam();
  std::unique_ptr<Estimator> belief = stripEstimator();
  const std::unique_ptr<Estimator> fresh = stripEstimator();
  const double prior_mean = fresh->mean()[2];
  const double prior_variance = fresh->varianceDiagonal()[2];

  const Measurement past = rowsMeasurement(grid, {0, Heading::kEast}, {1, 2, 3}, {0.05, 0.05, 0.05});
  uint64_t sequence = 0;
  for (int view = 0; view < 50; ++view) {
    belief->integrate(withVisibility(past, {1.0, 0.0, 0.3}, sequence++));
    ASSERT_NEAR(belief->mean()[2], prior_mean, 1e-12) << toString(method) << " view " << view;
    ASSERT_NEAR(belief->varianceDiagonal()[2], prior_variance, 1e-12) << toString(method) << " view " << view;
  }
  // The views did say something of the cells they saw.
  EXPECT_NE(belief->mean()[1], fresh->mean()[1]) << toString(method);
  EXPECT_NE(belief->mean()[3], fresh->mean()[3]) << toString(method);
  EXPECT_FALSE(fullRecovery(*belief, {2})) << toString(method);

  const Measurement facing = rowsMeasurement(grid, {3, Heading::kWest}, {2, 1, 0}, {0.95, 0.05, 0.05});
  for (int view = 0; view < 3; ++view) belief->integrate(withVisibility(facing, {1.0, 1.0, 1.0}, sequence++));
  EXPECT_GT(belief->mean()[2], prior_mean) << toString(method);
  EXPECT_TRUE(fullRecovery(*belief, {2})) << toString(method);
}

// Fully seen rows are the old measurement: visibility all 1 gives the belief
// of no visibility at all, bit for bit, in every method.
TEST_P(EveryMethodVisibility, EveryRowFullySeenIsTheMeasurementWithoutVisibility) {
  const InferenceMethod method = GetParam();
  std::unique_ptr<Estimator> without = stripEstimator();
  std::unique_ptr<Estimator> with = stripEstimator();
  const Measurement east = rowsMeasurement(grid, {0, Heading::kEast}, {1, 2, 3}, {0.05, 0.7, 0.2});
  const Measurement west = rowsMeasurement(grid, {3, Heading::kWest}, {2, 1, 0}, {0.95, 0.3, 0.05});
  for (uint64_t s = 0; s < 6; ++s) {
    const Measurement& m = s % 2 ? west : east;
    without->integrate(withVisibility(m, {}, s));
    with->integrate(withVisibility(m, {1.0, 1.0, 1.0}, s));
  }
  for (int cell = 0; cell < grid.cellCount(); ++cell) {
    EXPECT_EQ(with->mean()[cell], without->mean()[cell]) << toString(method) << " cell " << cell;
    EXPECT_EQ(with->varianceDiagonal()[cell], without->varianceDiagonal()[cell]) << toString(method) << " cell " << cell;
  }
}

INSTANTIATE_TEST_SUITE_P(Methods, EveryMethodVisibility, ::testing::ValuesIn(allInferenceMethods()),
                         [](const ::testing::TestParamInfo<InferenceMethod>& info) {
                           return std::string(toString(info.param));
                         });

// --- partly seen rows against brute force ---

// Case A's geometry (test_exact_posterior.cpp): a 3x1 grid, the robot in
// cell 0 looking east, rows cell 1 (l = 1) and cell 2 (l = 2); tinyModel
// (prior 0.1, sigma^2 = 0.04 l^2 lit, 0.01 l^2 dark), clipped noise read in
// the interior (half-normal densities), K_max = 3 (all 8 configurations).
// The visibility model: a target in a row of visibility v is seen with
// probability v and then lands as without occluders; unseen it lights no
// row. Enumerated in Python (math.erf, every configuration and every
// outcome of each in-view target: seen and landed in row 1, in row 2, or
// missed / unseen), m1 = y (0.35, 0.3) at v (0.5, 0.25), then m2 = y
// (0.45, 0.25) at v (1, 0.6):
//   r_u = 0:   after m1 P(occupied) = (0.1, 0.107255106977, 0.0847396771309),
//              after m2 (0.1, 0.971571207972, 0.0453410653497);
//   r_u = 0.5: after m1 (0.1, 0.100276192654, 0.0902299992941),
//              after m2 (0.1, 0.861598287886, 0.156675287988).
// (With v = 1 the same m1 gives (0.1, 0.114394179166, 0.0356872648468) at
// r_u = 0: the half-seen rows moved less.) At r_u = 0 the rows are
// independent and the occupancy filter's update is exact: its marginals are
// the enumeration's too.
struct PartlySeenCase {
  double r_u;
  double after[2][3];  // P(occupied) per cell after m1, then after m2
};

TEST(PartlySeenRows, ExactPosteriorAndOccupancyMatchBruteForceEnumeration) {
  const GridGeometry grid{3, 1, 1.0};
  const SensingAction east{0, Heading::kEast};
  const Measurement m1 = withVisibility(rowsMeasurement(grid, east, {1, 2}, {0.35, 0.3}), {0.5, 0.25}, 0);
  const Measurement m2 = withVisibility(rowsMeasurement(grid, east, {1, 2}, {0.45, 0.25}), {1.0, 0.6}, 1);
  const PartlySeenCase cases[] = {
      {0.0, {{0.1, 0.107255106977, 0.0847396771309}, {0.1, 0.971571207972, 0.0453410653497}}},
      {0.5, {{0.1, 0.100276192654, 0.0902299992941}, {0.1, 0.861598287886, 0.156675287988}}},
  };
  for (const PartlySeenCase& c : cases) {
    ExactPosterior exact(grid, tinyModel(c.r_u), exactParams(3, DetectionNoiseShape::kClipped));
    ASSERT_EQ(exact.hypothesisCount(), 8);
    OccupancyFilter occupancy(grid, tinyModel(c.r_u));
    const Measurement* const sequence[] = {&m1, &m2};
    for (int step = 0; step < 2; ++step) {
      exact.integrate(*sequence[step]);
      occupancy.integrate(*sequence[step]);
      for (int cell = 0; cell < 3; ++cell) {
        const double golden = c.after[step][cell];
        EXPECT_NEAR(exact.mean()[cell], golden, 1e-10) << "r_u " << c.r_u << " step " << step << " cell " << cell;
        if (c.r_u == 0.0) {
          EXPECT_NEAR(occupancy.mean()[cell], golden, 1e-10) << "step " << step << " cell " << cell;
        }
      }
    }
  }
}

// At r_u = 0 a lone row's log-odds increment is the mixture's, in closed
// form: log(v lambda + 1 - v), lambda = f_1(1 - y) / f_0(y) (half-normals of
// sigma_1^2, sigma_0^2); robust's with its own lambda~ likewise.
TEST(PartlySeenRows, OccupancyIncrementIsTheLogOfTheMixtureRatio) {
  const GridGeometry grid{3, 1, 1.0};
  const SensingAction east{0, Heading::kEast};
  for (double v : {0.0, 0.1, 0.5, 0.9, 1.0}) {
    for (double y : {0.05, 0.4, 0.9}) {
      const Measurement m = withVisibility(rowsMeasurement(grid, east, {1}, {y}), {v});
      const double lambda = std::exp(-(1 - y) * (1 - y) / 0.08 + y * y / 0.02) * std::sqrt(0.01 / 0.04);
      OccupancyFilter occupancy(grid, tinyModel(0.0));
      // Relative: the reference goes through exp and log of up to 30 nats.
      const double expected = std::log(v * lambda + 1 - v);
      EXPECT_NEAR(occupancy.logOddsIncrements(m)[0], expected, 1e-12 * (1 + std::abs(expected))) << v << " " << y;
      OccupancyParams robust_model = tinyModel(0.0);
      robust_model.robustness = {0.1, 0.05};
      OccupancyFilter robust(grid, robust_model, "robust");
      const double robust_lambda = std::exp(rowLogLikelihoodRatio(y, 1.0, robust_model));
      const double robust_expected = std::log(v * robust_lambda + 1 - v);
      EXPECT_NEAR(robust.logOddsIncrements(m)[0], robust_expected, 1e-12 * (1 + std::abs(robust_expected)))
          << v << " " << y;
    }
  }
}

// --- the Gaussian filters: each row moment-matched to its mixture ---

// One UnIK row below the detection threshold (no location field), seen v =
// 0.4: y = v beta + n, Var n = sigma^2(l) + v (1 - v), i.e. the scalar
// Kalman update of beta by y / v with variance (sigma^2 + v (1 - v)) / v^2.
// P_0 = I, prior mean 1 / M; sigma^2(1) = 0.005 (the paper's).
TEST(MomentMatchedGaussianRows, UnikRowIsTheKalmanUpdateOfTheMixturesMoments) {
  const GridGeometry grid{3, 1, 15.0};
  UnikFilter filter(grid, UnikParams{});
  const double v = 0.4;
  const double y = 0.3;
  filter.integrate(withVisibility(rowsMeasurement(grid, {0, Heading::kEast}, {1, 2}, {y, 0.1}), {v, 0.0}));
  const double r = (0.005 + v * (1 - v)) / (v * v);
  const double prior_mean = 1.0 / 3.0;
  EXPECT_NEAR(filter.mean()[1], prior_mean + (y / v - prior_mean) / (1.0 + r), 1e-13);
  EXPECT_NEAR(filter.varianceDiagonal()[1], 1.0 - 1.0 / (1.0 + r), 1e-13);
  // The hidden row and the robot's own cell: untouched.
  EXPECT_EQ(filter.mean()[2], prior_mean);
  EXPECT_EQ(filter.varianceDiagonal()[2], 1.0);
  EXPECT_EQ(filter.mean()[0], prior_mean);
  EXPECT_EQ(filter.varianceDiagonal()[0], 1.0);
}

// NATS: a row seen v reading y is the fully seen row reading y / v under a
// sensor of variance (sigma^2 + v (1 - v)) / v^2 (through its ordinary
// path), for a target's reading, a miss and an empty cell's.
TEST(MomentMatchedGaussianRows, NatsRowIsTheFullySeenRowOfTheMixturesMoments) {
  const GridGeometry grid{3, 1, 15.0};
  for (double v : {0.1, 0.5, 0.9}) {
    for (double y : {0.95, 0.3, 0.02}) {
      NatsParams params;
      NatsEstimator partly(grid, params);
      partly.integrate(withVisibility(rowsMeasurement(grid, {0, Heading::kEast}, {1}, {y}), {v}));
      NatsParams equivalent = params;
      // Range 1: sigma^2(1) is the coefficient whatever the exponent.
      equivalent.detection.coefficient = (params.detection.variance(1.0) + v * (1 - v)) / (v * v);
      NatsEstimator seen(grid, equivalent);
      seen.integrate(rowsMeasurement(grid, {0, Heading::kEast}, {1}, {y / v}));
      for (int cell = 0; cell < 3; ++cell) {
        EXPECT_NEAR(partly.mean()[cell], seen.mean()[cell], 1e-12) << v << " " << y;
        EXPECT_NEAR(partly.varianceDiagonal()[cell], seen.varianceDiagonal()[cell], 1e-12) << v << " " << y;
      }
    }
  }
}

// --- bad visibility: refused, nothing integrated ---

TEST(BadVisibility, RefusedByTheLedgerAndTheGuardedFiltersWithNothingIntegrated) {
  const GridGeometry grid{4, 1, 15.0};
  const Measurement good = rowsMeasurement(grid, {0, Heading::kEast}, {1, 2, 3}, {0.05, 0.9, 0.05});
  struct Case {
    std::vector<double> visibility;
    MeasurementError reason;
  };
  const Case cases[] = {
      {{1.0, std::numeric_limits<double>::quiet_NaN(), 1.0}, MeasurementError::kNonFinite},
      {{1.0, -0.1, 1.0}, MeasurementError::kValueOutOfRange},
      {{1.0, 1.1, 1.0}, MeasurementError::kValueOutOfRange},
      {{1.0, 1.0}, MeasurementError::kLengthMismatch},
  };
  MethodParams params = methodParamsForSensor(SensorModel{});
  MeasurementLedger ledger(grid, 1, 0);
  for (InferenceMethod method : {InferenceMethod::kRobust, InferenceMethod::kCalibrated}) {
    std::unique_ptr<Estimator> belief = makeEstimator(method, grid, params);
    const Eigen::VectorXd before = belief->mean();
    uint64_t sequence = 0;
    for (const Case& c : cases) {
      const Measurement bad = withVisibility(good, c.visibility, sequence++);
      EXPECT_EQ(validateMeasurement(bad, grid, 1).error, c.reason) << validateMeasurement(bad, grid, 1).detail;
      belief->integrate(bad);
    }
    EXPECT_EQ(belief->measurementsIntegrated(), 0) << toString(method);
    EXPECT_TRUE(belief->mean() == before) << toString(method);
    const auto& guarded = dynamic_cast<const OccupancyFilter&>(*belief);
    EXPECT_EQ(guarded.measurementsRefused(), 4) << toString(method);
    EXPECT_EQ(guarded.measurementsRefused(MeasurementError::kValueOutOfRange), 2) << toString(method);
  }
  for (const Case& c : cases) {
    const Admission a = ledger.admit(withVisibility(good, c.visibility, 7), 0);
    EXPECT_EQ(a.verdict, Verdict::kRejected);
    EXPECT_EQ(a.validation.error, c.reason) << a.validation.detail;
    EXPECT_NE(a.validation.detail.find("visibility"), std::string::npos) << a.validation.detail;
  }
  EXPECT_EQ(ledger.rejected(), 4u);
  EXPECT_EQ(ledger.accepted(), 0u);
  // The same measurement with a valid visibility is accepted.
  EXPECT_EQ(ledger.admit(withVisibility(good, {1.0, 0.0, 0.5}, 7), 0).verdict, Verdict::kAccepted);
}

// The ledger's content hash: fully seen (none, or every row 1) is one
// content; a different visibility is another (a conflict, not a duplicate).
TEST(BadVisibility, ContentHashTellsVisibilityApartButNotNoneFromAllSeen) {
  const GridGeometry grid{4, 1, 15.0};
  const Measurement m = rowsMeasurement(grid, {0, Heading::kEast}, {1, 2, 3}, {0.05, 0.9, 0.05});
  EXPECT_EQ(contentHash(withVisibility(m, {})), contentHash(withVisibility(m, {1.0, 1.0, 1.0})));
  EXPECT_NE(contentHash(withVisibility(m, {})), contentHash(withVisibility(m, {1.0, 0.0, 1.0})));
  EXPECT_NE(contentHash(withVisibility(m, {1.0, 0.5, 1.0})), contentHash(withVisibility(m, {1.0, 0.0, 1.0})));
}

}  // namespace
}  // namespace unik
