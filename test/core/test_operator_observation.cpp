// Operator observations (confirm/reject of one cell): validation and what
// each inference method does with one, against closed forms
// (docs/operator.md).
#include <gtest/gtest.h>

#include <cmath>

#include "unik_search/core/nats.hpp"
#include "unik_search/core/occupancy.hpp"
#include "unik_search/core/operator_observation.hpp"
#include "unik_search/core/team_sim.hpp"
#include "unik_search/core/unik.hpp"

namespace unik {
namespace {

const GridGeometry kGrid{8, 8, 15.0};

TEST(OperatorObservation, EncodesTheReportAsOneRowAtRangeZero) {
  const Measurement confirm = operatorObservation(2, 7, 19, true, 0.99);
  EXPECT_TRUE(isOperatorObservation(confirm));
  EXPECT_EQ(confirm.cells, std::vector<int>{19});
  EXPECT_EQ(confirm.y, std::vector<double>{0.99});
  EXPECT_TRUE(operatorSaysTarget(confirm));
  EXPECT_DOUBLE_EQ(operatorConfidence(confirm), 0.99);
  EXPECT_DOUBLE_EQ(operatorRowValue(confirm), 1.0);
  EXPECT_NEAR(operatorRowVariance(confirm), 1e-4, 1e-15);
  EXPECT_NEAR(operatorLogLikelihoodRatio(confirm), std::log(99.0), 1e-12);
  const Measurement reject = operatorObservation(2, 8, 19, false, 0.99);
  EXPECT_NEAR(reject.y[0], 0.01, 1e-15);
  EXPECT_FALSE(operatorSaysTarget(reject));
  EXPECT_DOUBLE_EQ(operatorRowValue(reject), 0.0);
  EXPECT_NEAR(operatorLogLikelihoodRatio(reject), -std::log(99.0), 1e-12);
  EXPECT_TRUE(validateMeasurement(confirm, kGrid, 3).ok());
  EXPECT_TRUE(validateMeasurement(reject, kGrid, 3).ok());
}

TEST(OperatorObservation, ValidationRefusesWhatNoOperatorSaid) {
  // Two rows at range 0: no sensor row, not an operator observation.
  Measurement two = operatorObservation(0, 1, 3, true, 0.9);
  two.cells.push_back(4);
  two.y.push_back(0.9);
  two.ranges.push_back(0.0);
  EXPECT_EQ(validateMeasurement(two, kGrid, 1).error, MeasurementError::kBadRange);
  // Confidence 0.5 says nothing; 1 is beyond the stated bound.
  EXPECT_EQ(validateMeasurement(operatorObservation(0, 1, 3, true, 0.5), kGrid, 1).error,
            MeasurementError::kValueOutOfRange);
  Measurement certain = operatorObservation(0, 1, 3, true, 0.9);
  certain.y[0] = 1.0;
  EXPECT_EQ(validateMeasurement(certain, kGrid, 1).error, MeasurementError::kValueOutOfRange);
  Measurement off_grid = operatorObservation(0, 1, 3, true, 0.9);
  off_grid.cells[0] = 64;
  EXPECT_EQ(validateMeasurement(off_grid, kGrid, 1).error, MeasurementError::kCellOffGrid);
  EXPECT_FALSE(validOperatorConfidence(0.5));
  EXPECT_TRUE(validOperatorConfidence(kMaxOperatorConfidence));
  EXPECT_FALSE(validOperatorConfidence(1.0));
}

// UnIK and LU: a scalar Kalman update of beta_cell with y = 1/0 and
// r = (1 - c)^2. From P_0 = I, mean m0 = 1/M: m = m0 + (y - m0) / (1 + r),
// var = r / (1 + r); no other cell moves (P_0 is diagonal).
TEST(OperatorObservation, KalmanMethodsUpdateTheCellWithVarianceOneMinusCSquared) {
  for (InferenceMethod method : {InferenceMethod::kUnik, InferenceMethod::kLu}) {
    auto filter = makeEstimator(method, kGrid, MethodParams());
    const double r = 0.1 * 0.1;  // c = 0.9
    const double m0 = 1.0 / kGrid.cellCount();
    filter->integrate(operatorObservation(0, 1, 10, true, 0.9));
    EXPECT_NEAR(filter->mean()[10], m0 + (1.0 - m0) / (1.0 + r), 1e-12) << filter->name();
    EXPECT_NEAR(filter->varianceDiagonal()[10], r / (1.0 + r), 1e-12) << filter->name();
    EXPECT_EQ(filter->mean()[11], m0);
    EXPECT_EQ(filter->varianceDiagonal()[11], 1.0);
    // A reject of that cell (c = 0.99, r2 = 1e-4) afterwards:
    // m2 = m1 + p1 / (p1 + r2) (0 - m1) = m1 r2 / (p1 + r2).
    const double m1 = m0 + (1.0 - m0) / (1.0 + r), p1 = r / (1.0 + r), r2 = 1e-4;
    filter->integrate(operatorObservation(0, 2, 10, false, 0.99));
    EXPECT_NEAR(filter->mean()[10], m1 * r2 / (p1 + r2), 1e-12) << filter->name();
    EXPECT_NEAR(filter->varianceDiagonal()[10], p1 * r2 / (p1 + r2), 1e-12) << filter->name();
    EXPECT_EQ(filter->measurementsIntegrated(), 2);
  }
}

// A reject takes a believed target out of the support: the cell the filter
// holds at ~1 after close detections ends below half the largest mean.
TEST(OperatorObservation, ARejectRemovesAFalseTargetFromTheUnikSupport) {
  auto filter = makeEstimator(InferenceMethod::kUnik, kGrid, MethodParams());
  // Two cells each seen at 1 cell range with y = 1 by a sensor.
  for (int cell : {10, 30}) {
    Measurement m;
    m.action.cell = cell - 1;
    m.action.heading = Heading::kEast;
    m.cells = {cell};
    m.y = {1.0};
    m.ranges = {1.0};
    filter->integrate(m);
  }
  EXPECT_EQ(filter->support(), (std::vector<int>{10, 30}));
  filter->integrate(operatorObservation(0, 1, 30, false, 0.99));
  EXPECT_EQ(filter->support(), std::vector<int>{10});
  EXPECT_LT(filter->mean()[30], 0.5 * filter->mean()[10]);
}

// NATS: the row adds 1/r to the cell's precision sum and y/r to its weighted sum.
TEST(OperatorObservation, NatsAddsOneLowVarianceRow) {
  NatsEstimator nats(kGrid, NatsParams());
  nats.integrate(operatorObservation(0, 1, 5, true, 0.99));
  nats.integrate(operatorObservation(0, 2, 6, false, 0.99));
  EXPECT_NEAR(nats.precisionSum()[5], 1e4, 1e-6);
  EXPECT_NEAR(nats.weightedSum()[5], 1e4, 1e-6);
  EXPECT_NEAR(nats.precisionSum()[6], 1e4, 1e-6);
  EXPECT_EQ(nats.weightedSum()[6], 0.0);
  EXPECT_EQ(nats.precisionSum()[7], 0.0);
  // beta_5 = 1e4 / (1e4 + 1 / gamma) with gamma ~ (2b + 1) / (1 + 2a) = 2.5.
  EXPECT_NEAR(nats.mean()[5], 1e4 / (1e4 + 1.0 / 2.5), 1e-5);
  EXPECT_EQ(nats.mean()[6], 0.0);
}

// Occupancy: log-odds += +-logit(c), exactly, and clamped like any update.
TEST(OperatorObservation, OccupancyMultipliesTheOddsByTheLikelihoodRatio) {
  OccupancyFilter filter(kGrid, OccupancyParams());
  const double prior = OccupancyParams().prior_probability;
  const double prior_odds = prior / (1.0 - prior);
  filter.integrate(operatorObservation(0, 1, 3, true, 0.99));
  filter.integrate(operatorObservation(0, 2, 4, false, 0.9));
  EXPECT_NEAR(filter.mean()[3], 99.0 * prior_odds / (1.0 + 99.0 * prior_odds), 1e-12);
  EXPECT_NEAR(filter.mean()[4], prior_odds / 9.0 / (1.0 + prior_odds / 9.0), 1e-12);
  EXPECT_NEAR(filter.mean()[5], prior, 1e-12);
  for (int k = 0; k < 20; ++k) filter.integrate(operatorObservation(0, 3 + k, 3, true, kMaxOperatorConfidence));
  EXPECT_EQ(filter.logOdds()[3], OccupancyFilter::kMaxLogOdds);
}

TEST(NoGoCells, AddsClearsAndMergesWithUnreachableCells) {
  NoGoCells no_go;
  EXPECT_TRUE(no_go.add({9, 3, 3}));
  EXPECT_FALSE(no_go.add({3}));
  EXPECT_EQ(no_go.cells(), (std::vector<int>{3, 9}));
  EXPECT_EQ(no_go.unionWith({9, 1}), (std::vector<int>{1, 3, 9}));
  EXPECT_TRUE(no_go.clear({9, 40}));
  EXPECT_FALSE(no_go.clear({40}));
  EXPECT_EQ(no_go.cells(), std::vector<int>{3});
  EXPECT_TRUE(no_go.add({5}));
  EXPECT_TRUE(no_go.clear({}));
  EXPECT_TRUE(no_go.cells().empty());
  EXPECT_FALSE(no_go.clear({}));
}

}  // namespace
}  // namespace unik
