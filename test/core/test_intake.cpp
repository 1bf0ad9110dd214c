// Admission of measurements (validation, de-duplication, counters), the rate
// limiter, and BeliefTracker under duplicated, reordered and malformed
// delivery. No ROS master.
#include <algorithm>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "unik_search/core/rng.hpp"
#include "unik_search/core/sensor.hpp"
#include "unik_search/core/team_sim.hpp"
#include "unik_search/core/belief_tracker.hpp"

namespace {

using unik::Admission;
using unik::BeliefTracker;
using unik::MeasurementLedger;
using unik::RateLimiter;
using unik::Verdict;

unik::GridGeometry grid8() {
  unik::GridGeometry g;
  g.width = 8;
  g.height = 8;
  return g;
}

// Measurements of a 3-robot team at random feasible actions.
std::vector<unik::Measurement> teamMeasurements(int count, uint64_t seed) {
  const unik::GridGeometry g = grid8();
  unik::Rng rng(seed);
  const unik::World world = unik::World::random(g, 3, rng);
  const unik::SimulatedSensor sensor(world, unik::SensorModel{});
  const unik::ActionSet actions(g, unik::FovParams{});
  std::vector<uint64_t> sequence(3, 0);
  std::vector<unik::Measurement> out;
  for (int i = 0; i < count; ++i) {
    const int robot = i % 3;
    out.push_back(sensor.sense(unik::randomAction(actions, rng), robot, sequence[robot]++, rng));
  }
  return out;
}

TEST(MeasurementLedger, AcceptsEachKeyOnceAndCountsEchoes) {
  const auto ms = teamMeasurements(6, 1);
  MeasurementLedger ledger(grid8(), 3, 0);
  for (const auto& m : ms) EXPECT_EQ(ledger.admit(m, 0).verdict, Verdict::kAccepted);
  for (const auto& m : ms) EXPECT_EQ(ledger.admit(m, 0).verdict, Verdict::kDuplicate);
  EXPECT_EQ(ledger.accepted(), 6u);
  EXPECT_EQ(ledger.duplicates(), 6u);
  EXPECT_EQ(ledger.conflicts(), 0u);
  EXPECT_EQ(ledger.rejected(), 0u);
}

TEST(MeasurementLedger, BootEpochExtendsTheKey) {
  const auto ms = teamMeasurements(1, 2);
  MeasurementLedger ledger(grid8(), 3, 0);
  EXPECT_EQ(ledger.admit(ms[0], 0).verdict, Verdict::kAccepted);
  // The same robot and sequence after a reboot is a new measurement.
  EXPECT_EQ(ledger.admit(ms[0], 1).verdict, Verdict::kAccepted);
  EXPECT_EQ(ledger.admit(ms[0], std::numeric_limits<uint64_t>::max()).verdict, Verdict::kAccepted);
  EXPECT_EQ(ledger.admit(ms[0], 1).verdict, Verdict::kDuplicate);
  EXPECT_EQ(ledger.accepted(), 3u);
}

TEST(MeasurementLedger, SameKeyWithOtherContentIsAConflictAndKeepsTheFirst) {
  const auto ms = teamMeasurements(4, 3);
  MeasurementLedger ledger(grid8(), 3, 0);
  ASSERT_EQ(ledger.admit(ms[0], 0).verdict, Verdict::kAccepted);
  unik::Measurement reboot = ms[3];  // robot 0, sequence 1: make it claim sequence 0
  reboot.sequence = ms[0].sequence;
  ASSERT_EQ(reboot.agent_id, ms[0].agent_id);
  EXPECT_EQ(ledger.admit(reboot, 0).verdict, Verdict::kConflict);
  unik::Measurement nudged = ms[0];
  nudged.y[0] = std::nextafter(nudged.y[0], 2.0);
  EXPECT_EQ(ledger.admit(nudged, 0).verdict, Verdict::kConflict);
  EXPECT_EQ(ledger.admit(ms[0], 0).verdict, Verdict::kDuplicate);
  EXPECT_EQ(ledger.conflicts(), 2u);
  EXPECT_EQ(ledger.accepted(), 1u);
}

TEST(MeasurementLedger, RejectsMalformedMeasurementsByReason) {
  const unik::GridGeometry g = grid8();
  const int max_rows = unik::ActionSet(g, unik::FovParams{}).maxFovSize();
  MeasurementLedger ledger(g, 3, max_rows);
  const unik::Measurement good = teamMeasurements(1, 4)[0];
  struct Case {
    unik::MeasurementError reason;
    void (*spoil)(unik::Measurement&);
  };
  const Case cases[] = {
      {unik::MeasurementError::kNonFinite, [](unik::Measurement& m) { m.y[0] = std::nan(""); }},
      {unik::MeasurementError::kNonFinite,
       [](unik::Measurement& m) { m.ranges.back() = std::numeric_limits<double>::infinity(); }},
      {unik::MeasurementError::kCellOffGrid, [](unik::Measurement& m) { m.cells[0] = 64; }},
      {unik::MeasurementError::kCellOffGrid, [](unik::Measurement& m) { m.cells[0] = -1; }},
      {unik::MeasurementError::kLengthMismatch, [](unik::Measurement& m) { m.y.pop_back(); }},
      {unik::MeasurementError::kUnknownAgent, [](unik::Measurement& m) { m.agent_id = 3; }},
      {unik::MeasurementError::kUnknownAgent, [](unik::Measurement& m) { m.agent_id = -1; }},
      {unik::MeasurementError::kBadAction,
       [](unik::Measurement& m) { m.action.heading = static_cast<unik::Heading>(9); }},
      {unik::MeasurementError::kValueOutOfRange, [](unik::Measurement& m) { m.y[0] = 1.5; }},
      {unik::MeasurementError::kBadRange, [](unik::Measurement& m) { m.ranges[0] = 0.0; }},
      {unik::MeasurementError::kDuplicateCell, [](unik::Measurement& m) { m.cells[1] = m.cells[0]; }},
      {unik::MeasurementError::kEmpty, [](unik::Measurement& m) { m.cells.clear(); m.y.clear(); m.ranges.clear(); }},
  };
  for (const Case& c : cases) {
    unik::Measurement bad = good;
    c.spoil(bad);
    const Admission a = ledger.admit(bad, 0);
    EXPECT_EQ(a.verdict, Verdict::kRejected) << unik::toString(c.reason);
    EXPECT_EQ(a.validation.error, c.reason) << a.validation.detail;
    EXPECT_FALSE(a.validation.detail.empty());
  }
  EXPECT_EQ(ledger.rejected(), std::size(cases));
  EXPECT_EQ(ledger.rejected(unik::MeasurementError::kNonFinite), 2u);
  EXPECT_EQ(ledger.rejected(unik::MeasurementError::kUnknownAgent), 2u);
  // A rejected measurement does not block its valid twin.
  EXPECT_EQ(ledger.admit(good, 0).verdict, Verdict::kAccepted);
}

TEST(RateLimiter, OneMessagePerKeyPerPeriodWithTheSuppressedCount) {
  RateLimiter limiter(5.0);
  uint64_t suppressed = 99;
  EXPECT_TRUE(limiter.allow(1, 100.0, &suppressed));
  EXPECT_EQ(suppressed, 0u);
  EXPECT_FALSE(limiter.allow(1, 101.0, &suppressed));
  EXPECT_FALSE(limiter.allow(1, 104.9, &suppressed));
  EXPECT_TRUE(limiter.allow(2, 104.9, &suppressed));  // keys are independent
  EXPECT_EQ(suppressed, 0u);
  EXPECT_TRUE(limiter.allow(1, 105.0, &suppressed));
  EXPECT_EQ(suppressed, 2u);
  EXPECT_FALSE(limiter.allow(1, 106.0, &suppressed));
  RateLimiter always(0.0);
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(always.allow(1, 1.0, &suppressed));
}

unik::InferenceParams inference(unik::InferenceMethod method) {
  unik::InferenceParams p;
  p.method = method;
  return p;
}

class TrackerDelivery : public ::testing::TestWithParam<unik::InferenceMethod> {};

// Duplicated and reordered delivery integrates each measurement once: the
// belief equals that of the unique measurements in first-arrival order.
TEST_P(TrackerDelivery, IntegratesEachMeasurementOnceWhateverTheDelivery) {
  const unik::GridGeometry g = grid8();
  const auto ms = teamMeasurements(30, 5);
  // Delivery: every measurement twice (own topic and team echo), shuffled,
  // plus malformed copies.
  std::vector<unik::Measurement> delivery;
  for (const auto& m : ms) {
    delivery.push_back(m);
    delivery.push_back(m);
  }
  unik::Rng rng(6);
  for (size_t i = delivery.size() - 1; i > 0; --i) std::swap(delivery[i], delivery[rng.uniformInt(i + 1)]);
  unik::Measurement nan = ms[4];
  nan.y[1] = std::nan("");
  unik::Measurement off = ms[5];
  off.cells[0] = 1000;
  unik::Measurement stranger = ms[6];
  stranger.agent_id = 7;
  delivery.insert(delivery.begin() + 10, nan);
  delivery.insert(delivery.begin() + 20, off);
  delivery.push_back(stranger);

  BeliefTracker tracker(0, 3, g, unik::FovParams{}, inference(GetParam()));
  std::vector<const unik::Measurement*> first_arrival;
  std::vector<std::pair<int, uint64_t>> seen;
  for (const auto& m : delivery) {
    const Admission a = tracker.offer(m, 0);
    if (a.verdict == Verdict::kAccepted) {
      first_arrival.push_back(&m);
      seen.emplace_back(m.agent_id, m.sequence);
    }
  }
  std::sort(seen.begin(), seen.end());
  EXPECT_EQ(std::adjacent_find(seen.begin(), seen.end()), seen.end()) << "a key was integrated twice";
  EXPECT_EQ(tracker.integrated(), 30u);
  EXPECT_EQ(tracker.estimator().measurementsIntegrated(), 30);
  EXPECT_EQ(tracker.measurementsPerRobot(), (std::vector<uint32_t>{10, 10, 10}));
  EXPECT_EQ(tracker.ledger().duplicates(), 30u);
  EXPECT_EQ(tracker.ledger().rejected(), 3u);

  auto reference = unik::makeEstimator(GetParam(), g, inference(GetParam()).params);
  for (const auto* m : first_arrival) reference->integrate(*m);
  EXPECT_EQ(tracker.estimator().mean(), reference->mean());
  EXPECT_EQ(tracker.estimator().varianceDiagonal(), reference->varianceDiagonal());

  const unik::BeliefState state = tracker.state();
  EXPECT_EQ(state.measurementsIntegrated(), 30u);
  EXPECT_EQ(state.robotsHeard(), 3u);
  EXPECT_EQ(state.support, reference->support());  // the method's own rule
  EXPECT_EQ(state.method, unik::toString(GetParam()));
}

TEST_P(TrackerDelivery, HoldsRequiredCountsPerRobot) {
  const auto ms = teamMeasurements(5, 7);  // robots 0,1,2,0,1
  BeliefTracker tracker(-1, 3, grid8(), unik::FovParams{}, inference(GetParam()));
  for (const auto& m : ms) tracker.offer(m, 0);
  EXPECT_TRUE(tracker.holds({}));
  EXPECT_TRUE(tracker.holds({2, 2, 1}));
  EXPECT_FALSE(tracker.holds({2, 2, 2}));
  EXPECT_EQ(tracker.firstMissing({2, 3, 2}), 1);
  EXPECT_FALSE(tracker.holds({0, 0, 0, 1}));  // a robot outside the team has nothing
  EXPECT_EQ(tracker.firstMissing({2, 2, 1}), -1);
}

INSTANTIATE_TEST_SUITE_P(Methods, TrackerDelivery,
                         ::testing::Values(unik::InferenceMethod::kUnik, unik::InferenceMethod::kLu,
                                           unik::InferenceMethod::kNats, unik::InferenceMethod::kOccupancy),
                         [](const auto& info) { return std::string(unik::toString(info.param)); });

}  // namespace
