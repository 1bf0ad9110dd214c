#include <gtest/gtest.h>

#include <cmath>

#include "unik_search/core/nats.hpp"

namespace unik {
namespace {

Measurement rowMeasurement(int cell, double y, double range) {
  Measurement m;
  m.action = {0, Heading::kEast};
  m.cells = {cell};
  m.y = {y};
  m.ranges = {range};
  return m;
}

// Two cells, one observed once (y = 0.8 at range 1, sigma^2 = 0.005), two EM
// iterations from gamma = 1e8 with a = 0.1, b = 1: worked by hand.
TEST(Nats, TwoEmIterationsByHand) {
  const GridGeometry grid{2, 1, 1.0};
  NatsParams params;
  params.em_iterations = 2;
  NatsEstimator nats(grid, params);
  nats.integrate(rowMeasurement(0, 0.8, 1.0));
  const double h = 1.0 / 0.005;   // precision of the one row
  const double s = 0.8 / 0.005;   // precision-weighted observation
  // Iteration 1.
  double var0 = 1.0 / (h + 1e-8);
  double beta0 = var0 * s;
  double gamma0 = (2.0 + beta0 * beta0 + var0) / 1.2;
  double var1 = 1e8;  // unobserved cell: variance = gamma
  double gamma1 = (2.0 + 0.0 + var1) / 1.2;
  // Iteration 2 (its Sig and beta are the posterior).
  const double post_var0 = 1.0 / (h + 1.0 / gamma0);
  const double post_beta0 = post_var0 * s;
  const double post_var1 = gamma1;
  const NatsPosterior& post = nats.posterior();
  EXPECT_NEAR(post.mean[0], post_beta0, 1e-14);
  EXPECT_NEAR(post.variance[0], post_var0, 1e-16);
  EXPECT_EQ(post.mean[1], 0.0);
  EXPECT_NEAR(post.variance[1], post_var1, 1e-6);
  EXPECT_NEAR(post.gamma[0], gamma0, 1e-12);
  EXPECT_NEAR(post.mean[0], 0.8 * 200.0 / (200.0 + 1.2 / (2.0 + 0.64)), 1e-3);
}

TEST(Nats, RepeatedRowsAddPrecision) {
  const GridGeometry grid{3, 1, 1.0};
  NatsEstimator once(grid, NatsParams{});
  NatsEstimator twice(grid, NatsParams{});
  once.integrate(rowMeasurement(1, 0.6, 2.0));
  twice.integrate(rowMeasurement(1, 0.6, 2.0));
  twice.integrate(rowMeasurement(1, 0.6, 2.0));
  EXPECT_DOUBLE_EQ(twice.precisionSum()[1], 2.0 * once.precisionSum()[1]);
  EXPECT_LT(twice.posterior().variance[1], once.posterior().variance[1]);
  EXPECT_EQ(twice.measurementsIntegrated(), 2);
}

// Golden values from the reference implementation (raminaghods/NATS,
// Synthetic_Code/NATS.py getPosterior, EMitr = 30) run with numpy on the same
// rows (numpy 1.24; the rows below, sigma^2 = 0.005 l^2). The reference's
// dense Sig_beta had no off-diagonal entry (max |offdiag| = 0), as the
// per-cell factorization predicts.
TEST(Nats, MatchesReferenceImplementationOnAFixedCase) {
  const GridGeometry grid{3, 3, 1.0};
  NatsEstimator nats(grid, NatsParams{});
  // rows: (cell, y, range)
  const double rows[][3] = {{0, 0.05, 1.0}, {1, 0.91, 1.0}, {4, 0.12, 2.0}, {1, 0.77, 2.0},
                            {2, 0.30, 3.0}, {4, 0.02, 1.0}, {7, 0.66, 3.0}};
  for (const auto& r : rows) nats.integrate(rowMeasurement(static_cast<int>(r[0]), r[1], r[2]));
  const NatsPosterior& post = nats.posterior();
  const double expected_mean[9] = {0.04985100350797953, 0.8804793305303116, 0.2925806869577524, 0.0,
                                  0.03990449580137373, 0.0, 0.0, 0.6458297578705035, 0.0};
  const double expected_var[9] = {0.004985100350797953, 0.003993103539820007, 0.04388710304366287,
                                 505536.3774178488, 0.003990449580137373, 505536.3774178488,
                                 505536.3774178488, 0.044033847127534324, 505536.3774178488};
  for (int i = 0; i < 9; ++i) {
    EXPECT_NEAR(post.mean[i], expected_mean[i], 1e-9 * std::max(1.0, std::abs(expected_mean[i]))) << i;
    EXPECT_NEAR(post.variance[i], expected_var[i], 1e-9 * std::max(1.0, expected_var[i])) << i;
  }
}

}  // namespace
}  // namespace unik
