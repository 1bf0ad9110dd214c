// P(done), the probability under a belief that its reported targets are all
// the targets and all real, and the team's stopping rule built on it
// (docs/declaration.md).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "test_helpers.hpp"
#include "tiny_models.hpp"
#include "unik_search/core/belief_tracker.hpp"
#include "unik_search/core/exact_posterior.hpp"
#include "unik_search/core/occupancy.hpp"
#include "unik_search/core/operator_observation.hpp"
#include "unik_search/core/planner.hpp"
#include "unik_search/core/rng.hpp"
#include "unik_search/core/sensor.hpp"
#include "unik_search/core/team_sim.hpp"
#include "unik_search/core/unik.hpp"

namespace unik {
namespace {

using test::exactParams;
using test::rowsMeasurement;
using test::tinyModel;

double phi(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

// Occupancy, 2x1 grid, prior 0.1: the operator confirms cell 0 at 0.99 (odds
// 1/9 * 99 = 11, p0 = 11/12) and denies cell 1 at 0.9 (odds 1/9 / 9 = 1/81,
// p1 = 1/82). The filter's belief is the product of its cells; its four
// configurations weigh {} (1/12)(81/82), {0} (11/12)(81/82), {1} (1/12)(1/82),
// {0,1} (11/12)(1/82). It reports {0}: P(done) = 891/984 = 0.905487804878.
TEST(ProbabilityDone, OccupancyIsTheProductOfItsCellsAgainstEnumeration) {
  const GridGeometry grid{2, 1, 1.0};
  OccupancyFilter filter(grid, tinyModel(1.0));
  filter.integrate(operatorObservation(0, 0, 0, true, 0.99));
  filter.integrate(operatorObservation(0, 1, 1, false, 0.9));
  ASSERT_EQ(filter.support(), std::vector<int>{0});
  EXPECT_NEAR(filter.probabilityDone(), 891.0 / 984.0, 1e-14);
  // Before any measurement nothing is reported: P(no target) = 0.9^2.
  EXPECT_NEAR(OccupancyFilter(grid, tinyModel(1.0)).probabilityDone(), 0.81, 1e-15);
  // 1000 cells at the default prior 0.02, nothing reported: 0.98^1000 = 1.6829673572e-09.
  EXPECT_NEAR(OccupancyFilter(GridGeometry{1000, 1, 1.0}, OccupancyParams{}).probabilityDone() / 1.6829673572159252e-09,
              1.0, 1e-10);
}

// The max-half rule may report cells with p < 0.5: P(done) is still the
// probability of the reported set. One operator confirm at 0.6 on a 2x1
// grid, prior 0.1: odds 1/9 * 1.5 = 1/6, p0 = 1/7, p1 = 0.1; both are above
// half the maximum (1/14): {0, 1} reported, P(done) = (1/7)(0.1).
TEST(ProbabilityDone, OccupancyUnderTheMaxHalfRuleIsThatOfTheReportedSet) {
  const GridGeometry grid{2, 1, 1.0};
  OccupancyParams model = tinyModel(1.0);
  model.support_rule = SupportRule::kMaxHalf;
  OccupancyFilter filter(grid, model);
  filter.integrate(operatorObservation(0, 0, 0, true, 0.6));
  ASSERT_EQ(filter.support(), (std::vector<int>{0, 1}));
  EXPECT_NEAR(filter.probabilityDone(), (1.0 / 7.0) * 0.1, 1e-15);
}

// Exact posterior, tiny case A of test_exact_posterior.cpp (3x1, K_max 2,
// prior r = 1/9 per target): after y = (0.9, 0.1) the log-likelihood gains
// over {} are 0 ({0}), 39.3001382464 ({1}, {0,1}), 37.8322869722 ({2},
// {0,2}), 38.3507906969 ({1,2}). Enumerating the 7 weights r^|S| e^gain by
// hand (Python): the reported set {1} holds 0.709153130316 of the mass (and
// cell 1's marginal is 0.818440989902, the golden value there).
TEST(ProbabilityDone, ExactIsTheMassOfTheReportedHypothesis) {
  const GridGeometry grid{3, 1, 1.0};
  ExactPosterior exact(grid, tinyModel(0.5), exactParams(2, DetectionNoiseShape::kTruncated));
  const SensingAction east{0, Heading::kEast};
  exact.integrate(rowsMeasurement(grid, east, {1, 2}, {0.9, 0.1}));
  ASSERT_EQ(exact.support(), std::vector<int>{1});
  EXPECT_NEAR(exact.probabilityDone(), 0.709153130316, 1e-9);
  // Before any measurement: P({}) = 1 / (1 + 3r + 3r^2) = 81 / 111.
  EXPECT_NEAR(ExactPosterior(grid, tinyModel(0.5), exactParams(2, DetectionNoiseShape::kTruncated)).probabilityDone(),
              81.0 / 111.0, 1e-14);
}

// Case B (2x2, clipped, r_u 0): y = 1 in cell 1 and 0 in cell 3 leave {3},
// {0,3}, {2,3} with weights r, r^2, r^2; {3} is reported: P(done) = 1 / (1 + 2r) = 9/11.
TEST(ProbabilityDone, ExactWithPointMassesAndAReportNoHypothesisHolds) {
  const GridGeometry grid{2, 2, 1.0};
  ExactPosterior exact(grid, tinyModel(0.0), exactParams(2, DetectionNoiseShape::kClipped));
  exact.integrate(rowsMeasurement(grid, {0, Heading::kEast}, {1, 3}, {1.0, 0.0}));
  ASSERT_EQ(exact.support(), std::vector<int>{3});
  EXPECT_NEAR(exact.probabilityDone(), 9.0 / 11.0, 1e-14);
}

// More cells reported than any hypothesis holds: 3x1, K_max 1, the max-half
// rule, the operator confirms cells 0 and 1 at 0.9999: p0 = p1 (the maximum),
// p2 = r / (1 + 19999 r + r) below half of it, so {0, 1} is reported, and no
// hypothesis has two cells: P(done) = 0.
TEST(ProbabilityDone, ExactReportNoHypothesisHoldsIsZero) {
  const GridGeometry grid{3, 1, 1.0};
  OccupancyParams model = tinyModel(0.0);
  model.support_rule = SupportRule::kMaxHalf;
  ExactPosterior exact(grid, model, exactParams(1, DetectionNoiseShape::kClipped));
  exact.integrate(operatorObservation(0, 0, 0, true, 0.9999));
  exact.integrate(operatorObservation(0, 1, 1, true, 0.9999));
  ASSERT_EQ(exact.support(), (std::vector<int>{0, 1}));
  EXPECT_EQ(exact.probabilityDone(), 0.0);
}

// The Gaussian rule of UnIK / NATS / LU on a hand case: mean (1, 0.1, 0.6),
// variance (0.04, 0.01, 0.09): tau = 0.5, reported {0, 2}:
// Phi(2.5) Phi(4) Phi(1/3) = 0.626623255007.
TEST(ProbabilityDone, GaussianMarginalsHandCase) {
  Eigen::VectorXd mean(3), variance(3);
  mean << 1.0, 0.1, 0.6;
  variance << 0.04, 0.01, 0.09;
  const std::vector<int> reported = estimatedSupport(mean);
  ASSERT_EQ(reported, (std::vector<int>{0, 2}));
  EXPECT_NEAR(gaussianProbabilityDone(mean, variance, reported), 0.626623255007, 1e-11);
  EXPECT_NEAR(gaussianProbabilityDone(mean, variance, reported), phi(2.5) * phi(4.0) * phi(1.0 / 3.0), 1e-15);
  // A zero variance decides its cell: on the reported side 1, else 0.
  variance[1] = 0.0;
  EXPECT_NEAR(gaussianProbabilityDone(mean, variance, reported), phi(2.5) * phi(1.0 / 3.0), 1e-15);
  // Cell 1 (sd 0, 0.1 < tau) reported: impossible.
  EXPECT_EQ(gaussianProbabilityDone(mean, variance, {0, 1, 2}), 0.0);
}

// Against a sampler: draw beta_i ~ N(mean_i, variance_i) and count the draws
// whose cells fall on their reported side of tau (200,000 draws, 5 SE).
TEST(ProbabilityDone, GaussianMarginalsAgainstASampler) {
  Eigen::VectorXd mean(5), variance(5);
  mean << 0.9, 0.45, 0.2, 0.7, -0.1;
  variance << 0.05, 0.02, 0.03, 0.1, 0.2;
  const std::vector<int> reported = estimatedSupport(mean);  // tau 0.45: {0, 3}
  ASSERT_EQ(reported, (std::vector<int>{0, 3}));
  const double tau = 0.45;
  Rng rng(11);
  const int draws = 200000;
  int done = 0;
  for (int d = 0; d < draws; ++d) {
    bool ok = true;
    for (int i = 0; i < 5; ++i) {
      const double beta = mean[i] + std::sqrt(variance[i]) * rng.normal();
      const bool is_reported = i == 0 || i == 3;
      ok = ok && (is_reported ? beta > tau : beta <= tau);
    }
    done += ok;
  }
  const double p = gaussianProbabilityDone(mean, variance, reported);
  EXPECT_NEAR(done / double(draws), p, 5.0 * std::sqrt(p * (1 - p) / draws));
}

// UnIK's prior: every mean 1/M = 1/16, variance 1: all 16 cells are above
// tau = 1/32 and reported; each is above tau with probability Phi(1/32):
// P(done) = Phi(1/32)^16 = 2.26269612831e-05.
TEST(ProbabilityDone, UnikPriorReportsEveryCell) {
  const GridGeometry grid{4, 4, 1.0};
  UnikFilter filter(grid, UnikParams{});
  ASSERT_EQ(filter.support().size(), 16u);
  EXPECT_NEAR(filter.probabilityDone() / 2.262696128314372e-05, 1.0, 1e-12);
}

TEST(ProbabilityDone, AMethodThatCannotSayNeverDeclares) {
  class Silent : public Estimator {
   public:
    void integrate(const Measurement&) override {}
    Eigen::VectorXd mean() const override { return Eigen::VectorXd::Zero(1); }
    Eigen::VectorXd varianceDiagonal() const override { return Eigen::VectorXd::Zero(1); }
    std::string name() const override { return "silent"; }
    std::unique_ptr<Estimator> clone() const override { return std::make_unique<Silent>(); }
  };
  EXPECT_TRUE(std::isnan(Silent().probabilityDone()));
  EXPECT_FALSE(declaresDone(Silent(), 0.49));
}

// The persistent rule on a scripted belief (P(done), reported set) per check,
// delta 0.05, persist 3: checks 1-2 meet it with {1}, 3 does not (streak
// broken), 4 meets it with {1}, 5-7 with {2} (a new set restarts the
// streak): declared at check 7. Persist 1 declares at check 1.
TEST(DeclareRule, PersistenceNeedsConsecutiveChecksWithTheSameReport) {
  class Scripted : public Estimator {
   public:
    void integrate(const Measurement&) override {}
    Eigen::VectorXd mean() const override { return Eigen::VectorXd::Zero(3); }
    Eigen::VectorXd varianceDiagonal() const override { return Eigen::VectorXd::Zero(3); }
    std::vector<int> support() const override { return reported; }
    double probabilityDone() const override { return p; }
    std::string name() const override { return "scripted"; }
    std::unique_ptr<Estimator> clone() const override { return std::make_unique<Scripted>(*this); }
    double p = 0.0;
    std::vector<int> reported;
  };
  const std::vector<std::pair<double, std::vector<int>>> script = {
      {0.96, {1}}, {0.97, {1}}, {0.5, {1}}, {0.96, {1}}, {0.96, {2}}, {0.96, {2}}, {0.99, {2}}, {0.1, {}}};
  for (int persist : {1, 3}) {
    DeclarationRule rule(0.05, persist);
    Scripted belief;
    int declared_at = -1;
    for (size_t i = 0; i < script.size(); ++i) {
      belief.p = script[i].first;
      belief.reported = script[i].second;
      const bool declared = rule.check(belief);
      if (declared && declared_at < 0) declared_at = static_cast<int>(i + 1);
      if (declared_at > 0) {
        EXPECT_TRUE(declared) << "sticky, check " << i + 1;
      }
    }
    EXPECT_EQ(declared_at, persist == 1 ? 1 : 7) << persist;
  }
  TeamParams team;
  team.declare_persist = 0;
  EXPECT_NE(team.validate().find("declare persist"), std::string::npos);
}

// A robot's tracker applies the rule after each accepted measurement: it
// declares at the first measurement after which its own belief's P(done) >=
// 1 - delta (persist 1), stays declared, and says after how many; a tracker
// without the rule (a planner replica) never declares; bad parameters throw.
// Checked against the published states themselves, on 8x8 with 2 targets.
TEST(DeclareRule, ABeliefTrackerDeclaresAtTheFirstMeasurementItsPDoneMeetsTheThreshold) {
  const GridGeometry grid{8, 8, 15.0};
  Rng world_rng(31);
  const World world = World::random(grid, 2, world_rng);
  const SimulatedSensor sensor(world, SensorModel{});
  const ActionSet actions(grid, FovParams{});
  InferenceParams inference;
  inference.method = InferenceMethod::kOccupancy;
  inference.params = methodParamsForSensor(SensorModel{});
  BeliefTracker robot(0, 1, grid, FovParams{}, inference);
  BeliefTracker replica(0, 1, grid, FovParams{}, inference);
  const DeclarationParams rule{0.05, 1};
  robot.applyDeclarationRule(rule);
  Rng rng(32);
  int first_met = -1;
  for (uint64_t t = 0; t < 400; ++t) {
    const Measurement m = sensor.sense(randomAction(actions, rng), 0, t, rng);
    ASSERT_EQ(robot.offer(m, 1).verdict, Verdict::kAccepted);
    replica.offer(m, 1);
    const BeliefState state = robot.state();
    if (first_met < 0 && state.probability_done >= 1.0 - rule.delta) first_met = static_cast<int>(t + 1);
    EXPECT_EQ(state.declared, first_met > 0) << "after " << t + 1;
    EXPECT_EQ(state.measurements_at_declaration, first_met > 0 ? static_cast<uint32_t>(first_met) : 0u);
    EXPECT_FALSE(replica.state().declared);
    EXPECT_EQ(replica.state().probability_done, state.probability_done);
  }
  ASSERT_GT(first_met, 0) << "the occupancy filter, matched, is sure of 2 targets on 64 cells within 400";
  BeliefTracker bad(0, 1, grid, FovParams{}, inference);
  EXPECT_THROW(bad.applyDeclarationRule({0.5, 1}), std::invalid_argument);
  EXPECT_THROW(bad.applyDeclarationRule({0.05, 0}), std::invalid_argument);
  EXPECT_EQ((DeclarationParams{0.0, 1}).validate(), "declare delta must be in (0, 0.5)");
}

TEST(DeclareDelta, TeamParamsRefuseDeltaOutsideTheOpenInterval) {
  TeamParams team;
  EXPECT_EQ(team.validate(), "");
  for (double bad : {0.0, 0.5, -1.0, 1.0, std::nan("")}) {
    team.declare_delta = bad;
    EXPECT_NE(team.validate().find("declare delta"), std::string::npos) << bad;
  }
  team.declare_delta = 0.001;
  EXPECT_EQ(team.validate(), "");
}

// Wilson score interval of a binomial share (z = 2.576: 99%).
struct Interval {
  double low, high;
};
Interval wilson(int hits, int n, double z) {
  const double p = double(hits) / n;
  const double centre = (p + z * z / (2 * n)) / (1 + z * z / n);
  const double half = z * std::sqrt(p * (1 - p) / n + z * z / (4.0 * n * n)) / (1 + z * z / n);
  return {centre - half, centre + half};
}

// The honesty of the rule, matched model: 4x4, random actions, T = 100,
// delta = 0.05, the paper's sensor at 0.005 and (noisier) 0.02 l^2, and
// worlds drawn from the methods' own prior (each cell a target with
// probability 1/16, the density of k = 1 here; at most K_max = 2 targets, as
// the exact posterior's truncation). Over 300 worlds, wrong declarations (not
// full recovery at the declaration, by the ground truth) must not exceed
// delta beyond the 99% Wilson interval: its lower end <= delta. The exact
// posterior is calibrated by construction under this model; the occupancy
// filter is an approximation, checked the same way. At least half the trials
// must declare, or the check says nothing. (Worlds of exactly k = 1 target
// are NOT the prior: there 14% of the exact posterior's declarations are
// wrong, every one of them "no target"; docs/declaration.md.)
TEST(DeclarationHonesty, WrongDeclarationsAtMostDeltaMatched) {
  const GridGeometry grid{4, 4, 15.0};
  for (double coefficient : {0.005, 0.02}) {
    SensorModel sensor;
    sensor.target_detection.coefficient = sensor.empty_detection.coefficient = coefficient;
    MethodParams params = methodParamsForSensor(sensor);
    params.occupancy.prior_probability = 1.0 / 16.0;
    params.exact.max_targets = 2;
    TeamParams team;
    team.max_measurements = 100;
    team.declare_delta = 0.05;
    const std::vector<InferenceMethod> methods = {InferenceMethod::kExact, InferenceMethod::kOccupancy};
    const int trials = 300;
    std::vector<int> declared(methods.size(), 0), wrong(methods.size(), 0);
    for (int trial = 0; trial < trials; ++trial) {
      Rng world_rng(deriveSeed(99, static_cast<uint64_t>(trial)));
      std::vector<int> targets;
      do {
        targets.clear();
        for (int cell = 0; cell < grid.cellCount(); ++cell) {
          if (world_rng.uniform() < params.occupancy.prior_probability) targets.push_back(cell);
        }
      } while (static_cast<int>(targets.size()) > params.exact.max_targets);
      const World world = World::fromTargets(grid, targets);
      const auto traces = runRandomPolicyTrial(world, sensor, methods, params, team,
                                               deriveSeed(100, static_cast<uint64_t>(trial)));
      for (size_t i = 0; i < traces.size(); ++i) {
        if (traces[i].declared_at < 0) continue;
        ++declared[i];
        wrong[i] += !traces[i].recovered[static_cast<size_t>(traces[i].declared_at - 1)];
      }
    }
    for (size_t i = 0; i < methods.size(); ++i) {
      const std::string label = std::string(toString(methods[i])) + " sigma^2 " + std::to_string(coefficient);
      ASSERT_GE(declared[i], trials / 2) << label;
      const Interval ci = wilson(wrong[i], declared[i], 2.576);
      EXPECT_LE(ci.low, team.declare_delta) << label << ": " << wrong[i] << " of " << declared[i] << " wrong";
      std::printf("[honesty] %s: %d/%d declared, %d wrong (99%% Wilson %.4f-%.4f)\n", label.c_str(), declared[i],
                  trials, wrong[i], ci.low, ci.high);
    }
  }
}

}  // namespace
}  // namespace unik
