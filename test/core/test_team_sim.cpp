#include <gtest/gtest.h>

#include <numeric>

#include "unik_search/core/team_sim.hpp"

namespace unik {
namespace {

TrialTrace thompson(int agents, double loss, double delay, int measurements, uint64_t seed,
                    int targets = 2, int size = 8, bool stop = false,
                    InferenceMethod method = InferenceMethod::kUnik) {
  const GridGeometry grid{size, size, 15.0};
  Rng rng(deriveSeed(seed, 1));
  const World world = World::random(grid, targets, rng);
  TeamParams team;
  team.agents = agents;
  team.comm_loss = loss;
  team.comm_delay = delay;
  team.max_measurements = measurements;
  team.stop_at_recovery = stop;
  return runThompsonTrial(world, SensorModel{}, method, MethodParams{}, team, seed);
}

TEST(TeamSim, CommLossOneGivesIndependentAgents) {
  const TrialTrace trace = thompson(3, 1.0, 0.0, 60, 4);
  ASSERT_EQ(trace.integrated_per_agent.size(), 3u);
  for (int j = 0; j < 3; ++j) EXPECT_EQ(trace.integrated_per_agent[j], trace.measurements_per_agent[j]);
  EXPECT_EQ(std::accumulate(trace.measurements_per_agent.begin(), trace.measurements_per_agent.end(), 0), 60);
}

TEST(TeamSim, NoLossNoDelayIsFullSharing) {
  const TrialTrace trace = thompson(3, 0.0, 0.0, 45, 5);
  for (int j = 0; j < 3; ++j) EXPECT_EQ(trace.integrated_per_agent[j], 45);
}

TEST(TeamSim, LossDropsTheExpectedShareOfSends) {
  const TrialTrace trace = thompson(4, 0.3, 0.0, 200, 6, 2, 8, false, InferenceMethod::kNats);
  int received = 0;
  int sends = 0;
  for (int j = 0; j < 4; ++j) {
    received += trace.integrated_per_agent[j] - trace.measurements_per_agent[j];
    sends += 200 - trace.measurements_per_agent[j];
  }
  const double p = 0.7;
  EXPECT_NEAR(received / double(sends), p, 5 * std::sqrt(p * (1 - p) / sends));
}

TEST(TeamSim, DelayedMessagesArriveLater) {
  // Messages still in flight at the end were sent in the last `delay` time.
  const TrialTrace trace = thompson(2, 0.0, 3.0, 40, 7, 2, 8, false, InferenceMethod::kNats);
  for (int j = 0; j < 2; ++j) {
    EXPECT_LT(trace.integrated_per_agent[j], 40);
    EXPECT_GE(trace.integrated_per_agent[j], 40 - 2 * 4);
  }
}

TEST(TeamSim, SameSeedSameTrace) {
  const TrialTrace a = thompson(2, 0.2, 0.5, 50, 9);
  const TrialTrace b = thompson(2, 0.2, 0.5, 50, 9);
  EXPECT_EQ(a.recovered, b.recovered);
  EXPECT_EQ(a.measurements_per_agent, b.measurements_per_agent);
  EXPECT_EQ(a.integrated_per_agent, b.integrated_per_agent);
}

TEST(TeamSim, TwoAgentTeamRecoversTwoTargetsOnEightByEight) {
  int recovered = 0;
  for (uint64_t seed = 0; seed < 10; ++seed) {
    const TrialTrace trace = thompson(2, 0.0, 0.0, 200, 100 + seed, 2, 8, true);
    recovered += trace.firstRecovery() > 0;
  }
  EXPECT_GE(recovered, 8);
}

TEST(TeamSim, RejectsBadTeamParameters) {
  const GridGeometry grid{4, 4, 15.0};
  Rng rng(1);
  const World world = World::random(grid, 1, rng);
  TeamParams team;
  team.comm_loss = 1.5;
  EXPECT_THROW(runThompsonTrial(world, SensorModel{}, InferenceMethod::kUnik, MethodParams{}, team, 1),
               std::invalid_argument);
}

}  // namespace
}  // namespace unik
