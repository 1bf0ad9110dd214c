#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "test_helpers.hpp"
#include "unik_search/core/sensor.hpp"
#include "unik_search/core/team_sim.hpp"
#include "unik_search/core/unik.hpp"

namespace unik {
namespace {

using test::matricesNear;

Measurement makeMeasurement(const GridGeometry& grid, const SensingAction& action,
                            const std::vector<double>& y) {
  const auto fov = fieldOfView(grid, action, FovParams{});
  Measurement m;
  m.action = action;
  for (size_t q = 0; q < fov.size(); ++q) {
    m.cells.push_back(fov[q].cell);
    m.ranges.push_back(fov[q].range_cells);
    m.y.push_back(q < y.size() ? y[q] : 0.05);
  }
  return m;
}

Eigen::MatrixXd selection(const GridGeometry& grid, const Measurement& m) {
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(static_cast<int>(m.cells.size()), grid.cellCount());
  for (size_t q = 0; q < m.cells.size(); ++q) x(static_cast<int>(q), m.cells[q]) = 1.0;
  return x;
}

// With lambda = 0 the Kalman filter is exact Bayesian inference for the
// linear-Gaussian model: after any measurements the posterior is
// P^-1 = P0^-1 + sum X^T Sigma^-1 X, mean = P (P0^-1 m0 + sum X^T Sigma^-1 y).
void expectClosedForm(const UnikParams& params, const std::vector<Measurement>& measurements) {
  const GridGeometry grid{6, 6, 15.0};
  UnikFilter filter(grid, params);
  const int m = grid.cellCount();
  Eigen::MatrixXd information = Eigen::MatrixXd::Identity(m, m) / params.prior_variance;
  Eigen::VectorXd weighted = Eigen::VectorXd::Constant(m, 1.0 / m) / params.prior_variance;
  for (const Measurement& meas : measurements) {
    filter.integrate(meas);
    const Eigen::MatrixXd x = selection(grid, meas);
    const Eigen::MatrixXd sigma = noiseCovariance(rowGeometry(grid, meas), meas.y, params);
    const Eigen::VectorXd y = Eigen::Map<const Eigen::VectorXd>(meas.y.data(), meas.y.size());
    const Eigen::MatrixXd sigma_inv = sigma.inverse();
    information += x.transpose() * sigma_inv * x;
    weighted += x.transpose() * sigma_inv * y;
  }
  const Eigen::MatrixXd p = information.inverse();
  EXPECT_TRUE(matricesNear(filter.covariance(), p, 1e-10));
  EXPECT_TRUE(matricesNear(filter.mean(), p * weighted, 1e-10));
}

TEST(UnikFilter, OneUpdateEqualsClosedFormWithoutLocationTerm) {
  const GridGeometry grid{6, 6, 15.0};
  UnikParams params;
  params.regularization = 0.0;
  params.prior_variance = 0.7;
  params.model_location = false;
  expectClosedForm(params, {makeMeasurement(grid, {grid.index(1, 1), Heading::kEast},
                                            {0.1, 0.8, 0.3, 0.0, 0.95})});
}

TEST(UnikFilter, SequentialUpdatesEqualBatchPosteriorWithLocationTerms) {
  const GridGeometry grid{6, 6, 15.0};
  UnikParams params;
  params.regularization = 0.0;
  params.swap_weighting = SwapWeighting::kUniform;
  std::vector<Measurement> ms = {
      makeMeasurement(grid, {grid.index(1, 1), Heading::kEast}, {0.1, 0.8, 0.3, 0.0, 0.95, 0.6}),
      makeMeasurement(grid, {grid.index(3, 0), Heading::kNorth}, {0.9, 0.2, 0.7}),
      makeMeasurement(grid, {grid.index(5, 5), Heading::kWest}, {0.0, 0.55, 1.0, 0.4})};
  // The location terms make Sigma_z non-diagonal here.
  const Eigen::MatrixXd sigma = noiseCovariance(rowGeometry(grid, ms[0]), ms[0].y, params);
  ASSERT_GT((sigma - Eigen::MatrixXd(sigma.diagonal().asDiagonal())).cwiseAbs().maxCoeff(), 0.1);
  expectClosedForm(params, ms);
}

// The worked example of Table I: a target seen at q3 with field
// {q1, ..., q5} and uniform probability adds 4/5 at (q3, q3), 1/5 at each
// (qi, qi) and -1/5 at (qi, q3); nothing between two other field cells.
TEST(NoiseCovariance, ReproducesTableOneExample) {
  UnikParams params;
  params.swap_weighting = SwapWeighting::kUniform;
  params.field_radial_cells = 1.0;
  params.field_angular_deg = 15.0;
  params.range_dependent_variance = false;
  params.constant_variance = 0.01;
  // q1..q5 along the line of sight; two more rows outside the field.
  std::vector<FovCell> rows = {{10, 2.0, 0.0}, {11, 2.5, 0.05}, {12, 3.0, 0.0}, {13, 3.5, -0.05},
                               {14, 4.0, 0.0}, {15, 3.0, 1.0},  {16, 4.5, 0.0}};
  const std::vector<double> y = {0.1, 0.2, 0.9, 0.1, 0.3, 0.2, 0.1};
  const auto fields = locationFields(rows, y, params);
  ASSERT_EQ(fields.size(), 1u);
  EXPECT_EQ(fields[0].observed_row, 2);
  EXPECT_EQ(fields[0].rows, (std::vector<int>{0, 1, 2, 3, 4}));
  Eigen::MatrixXd expected = Eigen::MatrixXd::Identity(7, 7) * 0.01;
  expected(2, 2) += 4.0 / 5.0;
  for (int q : {0, 1, 3, 4}) {
    expected(q, q) += 1.0 / 5.0;
    expected(q, 2) -= 1.0 / 5.0;
    expected(2, q) -= 1.0 / 5.0;
  }
  EXPECT_TRUE(matricesNear(noiseCovariance(rows, y, params), expected, 1e-15));
}

TEST(NoiseCovariance, RadialGaussianWeightsFollowTheRangeOffset) {
  UnikParams params;
  params.swap_weighting = SwapWeighting::kRadialGaussian;
  params.swap_radial_sigma_cells = 1.0;
  std::vector<FovCell> rows = {{1, 2.0, 0.0}, {2, 3.0, 0.0}, {3, 4.0, 0.0}};
  const auto fields = locationFields(rows, {0.0, 0.7, 0.0}, params);
  ASSERT_EQ(fields.size(), 1u);
  const double w = std::exp(-0.5);
  EXPECT_NEAR(fields[0].probability[0], w / (1 + 2 * w), 1e-15);
  EXPECT_NEAR(fields[0].probability[1], 1 / (1 + 2 * w), 1e-15);
}

TEST(NoiseCovariance, SymmetricPositiveDefiniteForRandomObservations) {
  const GridGeometry grid{16, 16, 15.0};
  const ActionSet actions(grid, FovParams{});
  Rng rng(4);
  for (SwapWeighting weighting : {SwapWeighting::kUniform, SwapWeighting::kRadialGaussian}) {
    UnikParams params;
    params.swap_weighting = weighting;
    for (int i = 0; i < 500; ++i) {
      const int id = actions.feasibleIds()[rng.uniformInt(actions.feasibleIds().size())];
      const auto& rows = actions.fov(id);
      std::vector<double> y(rows.size());
      for (double& v : y) v = rng.uniform();
      const Eigen::MatrixXd sigma = noiseCovariance(rows, y, params);
      ASSERT_EQ((sigma - sigma.transpose()).cwiseAbs().maxCoeff(), 0.0);
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(sigma);
      ASSERT_GT(eig.eigenvalues().minCoeff(), 0.0);
    }
  }
}

TEST(UnikFilter, CovarianceStaysSymmetricPositiveSemidefiniteOver10000Updates) {
  const GridGeometry grid{8, 8, 15.0};
  Rng rng(21);
  const World world = World::random(grid, 4, rng);
  const SimulatedSensor sensor(world, SensorModel{});
  const ActionSet actions(grid, FovParams{});
  UnikParams params;
  UnikFilter filter(grid, params);
  for (int t = 0; t < 10000; ++t) {
    filter.integrate(sensor.sense(randomAction(actions, rng), 0, t, rng));
    if (t % 500 == 499) {
      const Eigen::MatrixXd& p = filter.covariance();
      ASSERT_EQ((p - p.transpose()).cwiseAbs().maxCoeff(), 0.0) << "after " << t + 1;
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(p);
      ASSERT_GE(eig.eigenvalues().minCoeff(), -1e-12 * eig.eigenvalues().maxCoeff())
          << "after " << t + 1;
      ASSERT_TRUE(filter.meanRef().allFinite());
    }
  }
}

// With lambda > 0 (eq. 4's S = X P X^T + Sigma_z + lambda I) the filter is
// the textbook Joseph-form update of eq. (6) with K = P X^T S^-1.
TEST(UnikFilter, RegularizedUpdatesEqualTheJosephForm) {
  const GridGeometry grid{6, 6, 15.0};
  UnikParams params;
  params.regularization = 0.05;
  UnikFilter filter(grid, params);
  const int m = grid.cellCount();
  Eigen::MatrixXd p = Eigen::MatrixXd::Identity(m, m) * params.prior_variance;
  Eigen::VectorXd mean = Eigen::VectorXd::Constant(m, 1.0 / m);
  const std::vector<Measurement> ms = {
      makeMeasurement(grid, {grid.index(1, 1), Heading::kEast}, {0.1, 0.8, 0.3, 0.0, 0.95, 0.6}),
      makeMeasurement(grid, {grid.index(3, 0), Heading::kNorth}, {0.9, 0.2, 0.7})};
  for (const Measurement& meas : ms) {
    filter.integrate(meas);
    const Eigen::MatrixXd x = selection(grid, meas);
    const Eigen::MatrixXd sigma = noiseCovariance(rowGeometry(grid, meas), meas.y, params);
    const Eigen::VectorXd y = Eigen::Map<const Eigen::VectorXd>(meas.y.data(), meas.y.size());
    const Eigen::MatrixXd s = x * p * x.transpose() + sigma +
                              params.regularization * Eigen::MatrixXd::Identity(x.rows(), x.rows());
    const Eigen::MatrixXd k = p * x.transpose() * s.inverse();
    const Eigen::MatrixXd i_kx = Eigen::MatrixXd::Identity(m, m) - k * x;
    mean += k * (y - x * mean);
    p = i_kx * p * i_kx.transpose() + k * sigma * k.transpose();
  }
  EXPECT_TRUE(matricesNear(filter.covariance(), p, 1e-10));
  EXPECT_TRUE(matricesNear(filter.mean(), mean, 1e-10));
}

class SquareRootFactor : public ::testing::TestWithParam<double> {};

TEST_P(SquareRootFactor, TracksCovariance) {
  const GridGeometry grid{8, 8, 15.0};
  Rng rng(8);
  const World world = World::random(grid, 3, rng);
  const SimulatedSensor sensor(world, SensorModel{});
  const ActionSet actions(grid, FovParams{});
  UnikParams params;
  params.regularization = GetParam();  // 0: the Cholesky-of-S path; > 0: the lambda terms
  params.keep_square_root = true;
  UnikFilter filter(grid, params);
  for (int t = 0; t < 300; ++t) filter.integrate(sensor.sense(randomAction(actions, rng), 0, t, rng));
  const Eigen::MatrixXd& a = filter.squareRoot();
  EXPECT_TRUE(matricesNear(a * a.transpose(), filter.covariance(), 1e-10));
}

INSTANTIATE_TEST_SUITE_P(UnikFilter, SquareRootFactor, ::testing::Values(0.0, 1e-3));

TEST(UnikFilter, LuBinarizesObservations) {
  const GridGeometry grid{6, 6, 15.0};
  const Measurement m = makeMeasurement(grid, {grid.index(1, 1), Heading::kEast}, {0.1, 0.6, 0.49});
  UnikParams lu = luParams(UnikParams{});
  lu.regularization = 0.0;
  UnikFilter filter(grid, lu, "lu");
  filter.integrate(m);
  Measurement binary = m;
  for (double& v : binary.y) v = v >= 0.5 ? 1.0 : 0.0;
  UnikFilter reference(grid, lu, "lu");
  reference.update(binary.cells, Eigen::Map<const Eigen::VectorXd>(binary.y.data(), binary.y.size()),
                   noiseCovariance(rowGeometry(grid, binary), binary.y, lu));
  EXPECT_TRUE(matricesNear(filter.mean(), reference.mean(), 0.0));
  // Constant detection variance, independent of range.
  const std::vector<double> nothing_seen(binary.cells.size(), 0.0);
  const Eigen::MatrixXd sigma = noiseCovariance(rowGeometry(grid, binary), nothing_seen, lu);
  ASSERT_GE(sigma.rows(), 5);
  EXPECT_NE(binary.ranges[0], binary.ranges[4]);
  EXPECT_DOUBLE_EQ(sigma(0, 0), sigma(4, 4));
}

// With the default ground truth (r_u = 1 cell: a target is perceived in its
// own cell only ~40% of the time at 3 cells) one target on 8x8 is found by
// random sensing in most trials within 300 measurements.
TEST(UnikFilter, RecoversOneTargetOnEightByEightWithRandomActions) {
  const GridGeometry grid{8, 8, 15.0};
  int ever = 0;
  int at_end = 0;
  for (int trial = 0; trial < 20; ++trial) {
    Rng rng(deriveSeed(99, trial));
    const World world = World::random(grid, 1, rng);
    TeamParams team;
    team.max_measurements = 300;
    const auto traces = runRandomPolicyTrial(world, SensorModel{}, {InferenceMethod::kUnik},
                                             MethodParams{}, team, deriveSeed(100, trial));
    ever += traces[0].firstRecovery() > 0;
    at_end += traces[0].recovered.back();
  }
  EXPECT_GE(ever, 17);
  EXPECT_GE(at_end, 13);
}

TEST(UnikFilter, RecoversOneTargetQuicklyWithoutLocationNoise) {
  const GridGeometry grid{8, 8, 15.0};
  SensorModel sensor;
  sensor.location.radial_sigma_cells = 0.0;
  for (int trial = 0; trial < 10; ++trial) {
    Rng rng(deriveSeed(7, trial));
    const World world = World::random(grid, 1, rng);
    TeamParams team;
    team.max_measurements = 100;
    const auto traces = runRandomPolicyTrial(world, sensor, {InferenceMethod::kUnik}, MethodParams{},
                                             team, deriveSeed(8, trial));
    EXPECT_TRUE(traces[0].recovered.back()) << "trial " << trial;
  }
}

TEST(Support, HalfMaxRule) {
  Eigen::VectorXd mean(5);
  mean << 0.1, 0.9, 0.46, 0.44, -0.2;
  EXPECT_EQ(estimatedSupport(mean), (std::vector<int>{1, 2}));
  EXPECT_TRUE(fullRecovery(mean, {2, 1}));
  EXPECT_FALSE(fullRecovery(mean, {1}));
  EXPECT_TRUE(estimatedSupport(Eigen::VectorXd::Constant(4, -1.0)).empty());
}

}  // namespace
}  // namespace unik
