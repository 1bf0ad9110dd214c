#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <set>

#include "test_helpers.hpp"
#include "unik_search/core/planner.hpp"
#include "unik_search/core/sensor.hpp"

namespace unik {
namespace {

UnikFilter filterWithHistory(const GridGeometry& grid, int measurements, uint64_t seed,
                             const UnikParams& params = UnikParams{}) {
  Rng rng(seed);
  const World world = World::random(grid, 2, rng);
  const SimulatedSensor sensor(world, SensorModel{});
  const ActionSet actions(grid, FovParams{});
  UnikFilter filter(grid, params);
  for (int t = 0; t < measurements; ++t) filter.integrate(sensor.sense(randomAction(actions, rng), 0, t, rng));
  return filter;
}

// The closed-form expectations of eq. (8) against a Monte-Carlo estimate:
// draw z ~ N(X beta_tilde, Sigma_z), form beta_hat_t = beta_hat + K (z - X
// beta_hat) with dense algebra, average the two squared norms.
TEST(TsUnikReward, ClosedFormMatchesMonteCarlo) {
  const GridGeometry grid{5, 5, 15.0};
  const ActionSet actions(grid, FovParams{});
  const UnikFilter filter = filterWithHistory(grid, 12, 3);
  TsUnikParams params;
  params.lookahead = LookaheadNoise::kSampleDetections;  // the path with location terms
  const TsUnikPlanner planner(actions, params);
  Rng rng(17);
  Eigen::VectorXd sample = TsUnikPlanner::samplePosterior(filter, rng);
  sample[grid.index(2, 3)] = 0.9;  // make sure some look-ahead rows cross c_thr
  const std::vector<RewardTerms> closed = planner.rewards(filter, sample);
  const Eigen::MatrixXd& p = filter.covariance();
  const Eigen::VectorXd& mean = filter.meanRef();
  const int m = grid.cellCount();
  int checked = 0;
  for (size_t a = 0; a < actions.feasibleIds().size(); a += 9) {
    const auto& rows = actions.fov(actions.feasibleIds()[a]);
    const int q = static_cast<int>(rows.size());
    Eigen::MatrixXd x = Eigen::MatrixXd::Zero(q, m);
    std::vector<double> y_lookahead(q);
    for (int i = 0; i < q; ++i) {
      x(i, rows[i].cell) = 1.0;
      y_lookahead[i] = sample[rows[i].cell];
    }
    const Eigen::MatrixXd sigma = noiseCovariance(rows, y_lookahead, filter.params());
    const Eigen::MatrixXd s = x * p * x.transpose() + sigma +
                              filter.params().regularization * Eigen::MatrixXd::Identity(q, q);
    const Eigen::MatrixXd k = p * x.transpose() * s.inverse();
    const Eigen::MatrixXd chol = sigma.llt().matrixL();
    const int n = 40000;
    double sum_num = 0.0;
    double sum_num2 = 0.0;
    double sum_den = 0.0;
    double sum_den2 = 0.0;
    Eigen::VectorXd e(q);
    for (int draw = 0; draw < n; ++draw) {
      for (int i = 0; i < q; ++i) e[i] = rng.normal();
      const Eigen::VectorXd z = x * sample + chol * e;
      const Eigen::VectorXd next = mean + k * (z - x * mean);
      const double num = (sample - next).squaredNorm();
      const double den = next.squaredNorm();
      sum_num += num;
      sum_num2 += num * num;
      sum_den += den;
      sum_den2 += den * den;
    }
    const double mc_num = sum_num / n;
    const double mc_den = sum_den / n;
    const double se_num = std::sqrt((sum_num2 / n - mc_num * mc_num) / n);
    const double se_den = std::sqrt((sum_den2 / n - mc_den * mc_den) / n);
    EXPECT_NEAR(-closed[a].numerator, mc_num, 5.0 * se_num + 1e-12) << "action " << a;
    EXPECT_NEAR(closed[a].denominator, mc_den, 5.0 * se_den + 1e-12) << "action " << a;
    ++checked;
  }
  EXPECT_GE(checked, 8);
}

// Every action's terms against the same expectations written with dense
// M x M algebra: K = P X^T S^-1, E||(I - KX) d||^2 + tr(K Sigma K^T), ...
TEST(TsUnikReward, ClosedFormMatchesDenseAlgebraForEveryAction) {
  for (LookaheadNoise lookahead : {LookaheadNoise::kSampleDetections, LookaheadNoise::kDetectionOnly}) {
    const GridGeometry grid{7, 6, 15.0};
    const ActionSet actions(grid, FovParams{});
    const UnikFilter filter = filterWithHistory(grid, 15, 11);
    TsUnikParams params;
    params.lookahead = lookahead;
    const TsUnikPlanner planner(actions, params);
    Rng rng(5);
    const Eigen::VectorXd sample = TsUnikPlanner::samplePosterior(filter, rng);
    const std::vector<RewardTerms> closed = planner.rewards(filter, sample);
    const Eigen::MatrixXd& p = filter.covariance();
    const Eigen::VectorXd& mean = filter.meanRef();
    const Eigen::VectorXd d = sample - mean;
    const int m = grid.cellCount();
    for (size_t a = 0; a < actions.feasibleIds().size(); ++a) {
      const auto& rows = actions.fov(actions.feasibleIds()[a]);
      const int q = static_cast<int>(rows.size());
      Eigen::MatrixXd x = Eigen::MatrixXd::Zero(q, m);
      std::vector<double> y(q, 0.0);
      for (int i = 0; i < q; ++i) {
        x(i, rows[i].cell) = 1.0;
        if (lookahead == LookaheadNoise::kSampleDetections) y[i] = sample[rows[i].cell];
      }
      const Eigen::MatrixXd sigma = noiseCovariance(rows, y, filter.params());
      const Eigen::MatrixXd s = x * p * x.transpose() + sigma +
                                filter.params().regularization * Eigen::MatrixXd::Identity(q, q);
      const Eigen::MatrixXd k = p * x.transpose() * s.inverse();
      const double trace = (k * sigma * k.transpose()).trace();
      const double num = ((Eigen::MatrixXd::Identity(m, m) - k * x) * d).squaredNorm() + trace;
      const double den = (mean + k * x * d).squaredNorm() + trace;
      ASSERT_NEAR(-closed[a].numerator, num, 1e-10 * num) << "action " << a;
      ASSERT_NEAR(closed[a].denominator, den, 1e-10 * den) << "action " << a;
    }
  }
}

// The band of P^2 a filter keeps current through its updates equals the one
// formed from P, and decisions read the same numbers either way.
TEST(CovarianceBand, MaintainedSquareMatchesFormedSquare) {
  const GridGeometry grid{20, 9, 15.0};  // wide enough for span-wise blocks
  const ActionSet actions(grid, FovParams{});
  const TsUnikPlanner planner(actions, TsUnikParams{});
  Rng rng(31);
  const World world = World::random(grid, 4, rng);
  const SimulatedSensor sensor(world, SensorModel{});
  UnikFilter kept(grid, UnikParams{});
  kept.maintainSquaredBand(planner.band());
  UnikFilter plain(grid, UnikParams{});
  for (int t = 0; t < 60; ++t) {
    const Measurement m = sensor.sense(randomAction(actions, rng), 0, t, rng);
    kept.integrate(m);
    plain.integrate(m);
  }
  std::vector<double> formed;
  planner.band()->square(plain.covariance(), &formed);
  const std::vector<double>* maintained = kept.squaredBand(*planner.band());
  ASSERT_NE(maintained, nullptr);
  double worst = 0.0;
  double scale = 0.0;
  for (size_t k = 0; k < formed.size(); ++k) {
    worst = std::max(worst, std::abs((*maintained)[k] - formed[k]));
    scale = std::max(scale, std::abs(formed[k]));
  }
  EXPECT_LT(worst, 1e-12 * scale);
  const Eigen::VectorXd sample = TsUnikPlanner::samplePosterior(plain, rng);
  const auto a = planner.rewards(kept, sample);
  const auto b = planner.rewards(plain, sample);
  for (size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i].reward(), b[i].reward(), 1e-12) << i;
}

// A belief that is certain everywhere except a 2x2 block in one corner: the
// planner must look at that block.
TEST(TsUnikPlanner, PicksTheObviouslyInformativeAction) {
  const GridGeometry grid{10, 10, 15.0};
  const ActionSet actions(grid, FovParams{});
  UnikParams params;
  UnikFilter filter(grid, params);
  const std::set<int> unknown = {grid.index(8, 8), grid.index(9, 8), grid.index(8, 9), grid.index(9, 9)};
  // Observe every other cell many times as empty.
  for (int repeat = 0; repeat < 5; ++repeat) {
    for (int cell = 0; cell < grid.cellCount(); ++cell) {
      if (unknown.count(cell)) continue;
      Measurement m;
      m.action = {cell, Heading::kNorth};
      m.cells = {cell};
      m.y = {0.0};
      m.ranges = {1.0};
      filter.integrate(m);
    }
  }
  const TsUnikPlanner planner(actions, TsUnikParams{});
  // Only 40 of the 360 feasible actions see 2 or more of the 4 unknown cells.
  int total = 0;
  for (uint64_t seed = 0; seed < 10; ++seed) {
    Rng rng(seed);
    const Decision d = planner.decide(filter, -1, rng);
    int covered = 0;
    for (const FovCell& c : actions.fov(d.action.id())) covered += unknown.count(c.cell);
    EXPECT_GE(covered, 2) << "seed " << seed << ": chose cell " << d.action.cell << " heading "
                          << toString(d.action.heading);
    total += covered;
  }
  EXPECT_GE(total, 25);
}

TEST(TsUnikPlanner, SameSeedSameDecision) {
  const GridGeometry grid{8, 8, 15.0};
  const ActionSet actions(grid, FovParams{});
  const UnikFilter filter = filterWithHistory(grid, 20, 5);
  const TsUnikPlanner planner(actions, TsUnikParams{});
  Rng a(42);
  Rng b(42);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(planner.decide(filter, 3, a).action, planner.decide(filter, 3, b).action);
}

TEST(TsUnikPlanner, SquareRootSamplerHasTheRightCovariance) {
  const GridGeometry grid{4, 4, 15.0};
  UnikParams params;
  params.keep_square_root = true;
  const UnikFilter filter = filterWithHistory(grid, 10, 2, params);
  Rng rng(1);
  const int n = 60000;
  const int m = grid.cellCount();
  Eigen::MatrixXd second = Eigen::MatrixXd::Zero(m, m);
  for (int i = 0; i < n; ++i) {
    const Eigen::VectorXd d = TsUnikPlanner::samplePosterior(filter, rng) - filter.meanRef();
    second += d * d.transpose();
  }
  second /= n;
  const Eigen::MatrixXd& p = filter.covariance();
  const double scale = p.diagonal().maxCoeff();
  EXPECT_TRUE(test::matricesNear(second, p, 0.03 * scale));
}

TEST(SelectAction, BreaksTiesUniformlyAndHonoursTravelPenalty) {
  const GridGeometry grid{4, 1, 1.0};
  const ActionSet actions(grid, FovParams{});
  // Equal rewards everywhere: without a penalty every action is equally likely.
  std::vector<double> flat(actions.feasibleIds().size(), -1.0);
  Rng rng(3);
  std::vector<int> counts(actions.feasibleIds().size(), 0);
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const Decision d = selectAction(actions, flat, -1, PlanningParams{}, rng);
    const auto it = std::find(actions.feasibleIds().begin(), actions.feasibleIds().end(), d.action.id());
    counts[it - actions.feasibleIds().begin()]++;
  }
  const double p = 1.0 / counts.size();
  for (int c : counts) EXPECT_NEAR(c / double(n), p, 5 * std::sqrt(p * (1 - p) / n));
  // With a travel penalty the actions at the robot's cell win.
  PlanningParams penalized;
  penalized.travel_penalty = 0.5;
  const Decision d = selectAction(actions, flat, grid.index(2, 0), penalized, rng);
  EXPECT_EQ(d.action.cell, grid.index(2, 0));
  // Reachability limits the candidates.
  PlanningParams reach;
  reach.max_travel_cells = 1.0;
  std::vector<double> prefer_far(actions.feasibleIds().size(), 0.0);
  for (size_t i = 0; i < prefer_far.size(); ++i) {
    prefer_far[i] = SensingAction::fromId(actions.feasibleIds()[i]).cell == grid.index(3, 0) ? 1.0 : 0.0;
  }
  EXPECT_NE(selectAction(actions, prefer_far, grid.index(0, 0), reach, rng).action.cell, grid.index(3, 0));
  EXPECT_EQ(selectAction(actions, prefer_far, grid.index(2, 0), reach, rng).action.cell, grid.index(3, 0));
}

// NATS-TS's O(Q) look-ahead loss against the reference's dense formulation:
// Sig = (Xt^T D^-1 Xt + Gamma^-1)^-1, beta_t = Sig Xt^T D^-1 [y; x beta_tilde].
TEST(NatsTsPlanner, LossesMatchDenseLookahead) {
  const GridGeometry grid{5, 4, 15.0};
  const ActionSet actions(grid, FovParams{});
  Rng rng(12);
  const World world = World::random(grid, 2, rng);
  const SimulatedSensor sensor(world, SensorModel{});
  NatsEstimator nats(grid, NatsParams{});
  std::vector<Measurement> history;
  for (int t = 0; t < 6; ++t) {
    history.push_back(sensor.sense(randomAction(actions, rng), 0, t, rng));
    nats.integrate(history.back());
  }
  const NatsTsPlanner planner(actions, NatsTsParams{});
  const Eigen::VectorXd sample = planner.sample(nats, rng);
  const std::vector<double> fast = planner.losses(nats, sample);
  const NatsPosterior& post = nats.posterior();
  const int m = grid.cellCount();
  for (size_t a = 0; a < actions.feasibleIds().size(); ++a) {
    const auto& rows = actions.fov(actions.feasibleIds()[a]);
    Eigen::MatrixXd info = Eigen::MatrixXd(post.gamma.cwiseInverse().asDiagonal());
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(m);
    for (const Measurement& h : history) {
      for (size_t q = 0; q < h.cells.size(); ++q) {
        const double v = 0.005 * h.ranges[q] * h.ranges[q];
        info(h.cells[q], h.cells[q]) += 1.0 / v;
        rhs[h.cells[q]] += h.y[q] / v;
      }
    }
    for (const FovCell& c : rows) {
      const double v = 0.005 * c.range_cells * c.range_cells;
      info(c.cell, c.cell) += 1.0 / v;
      rhs[c.cell] += sample[c.cell] / v;
    }
    const Eigen::VectorXd next = info.inverse() * rhs;
    double loss = (next - sample).lpNorm<1>();
    const double thr_next = next.maxCoeff() / 2.0;
    const double thr_sample = sample.maxCoeff() / 2.0;
    bool differ = false;
    for (int i = 0; i < m; ++i) {
      differ |= (std::nearbyint(next[i]) > thr_next) != (std::nearbyint(sample[i]) > thr_sample);
    }
    loss += differ ? 0.01 : 0.0;
    EXPECT_NEAR(fast[a], loss, 1e-9) << "action " << a;
  }
}

}  // namespace
}  // namespace unik
