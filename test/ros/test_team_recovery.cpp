// A 2-robot team in one master (rostest team_recovery.test: sim_team.launch
// with 2 robots, 2 targets, 8x8): the team's belief recovers both targets
// within the budget, at exactly the measurement the in-process reference of
// the same seed does (found by replaying the team estimator's integration
// log, so that it does not depend on when this node connected), and every
// robot integrated the same measurements in the same order as the team.
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <unik_search/Belief.h>
#include <unik_search/GetIntegrated.h>
#include <unik_search/GroundTruth.h>

#include "ros_test_helpers.hpp"
#include "unik_search/core/estimator.hpp"
#include "unik_search/core/belief_tracker.hpp"
#include "unik_search/ros/conversions.hpp"
#include "unik_search/core/lockstep_sim.hpp"
#include "unik_search/ros/params.hpp"

namespace {

using unik_test::waitFor;

// The integration log of an estimator: (robot, sequence) in order, and the
// messages themselves.
std::vector<unik_search::Measurement> integrationLog(ros::NodeHandle& nh, const std::string& ns, uint32_t count) {
  ros::ServiceClient log = nh.serviceClient<unik_search::GetIntegrated>(ns + "/integrated_log");
  unik_search::GetIntegrated srv;
  srv.request.max_count = count;
  std::vector<unik_search::Measurement> out;
  // An estimator may still be integrating the latest measurement.
  waitFor([&] { return log.call(srv) && srv.response.measurements.size() >= count; }, 10.0);
  return srv.response.measurements;
}

std::vector<std::pair<int, uint64_t>> keys(const std::vector<unik_search::Measurement>& log) {
  std::vector<std::pair<int, uint64_t>> out;
  for (const auto& m : log) out.emplace_back(m.robot_id, m.sequence);
  return out;
}

TEST(TeamRecovery, TwoRobotsRecoverTwoTargetsOnEightByEight) {
  ros::NodeHandle nh;
  ros::NodeHandle test_params("~");
  int budget = 0;
  double timeout_s = 0.0;
  ASSERT_TRUE(test_params.getParam("budget", budget));
  ASSERT_TRUE(test_params.getParam("timeout", timeout_s));

  // means[topic][count]: the belief means this node received (it may connect
  // after the first few).
  std::map<std::string, std::map<uint32_t, std::vector<double>>> means;
  unik_search::Belief::ConstPtr team_latest;
  unik_search::GroundTruth::ConstPtr truth;
  std::vector<ros::Subscriber> subs;
  for (const std::string topic : {"/team/belief", "/robot_0/belief", "/robot_1/belief"}) {
    subs.push_back(nh.subscribe<unik_search::Belief>(topic, 1000, [&, topic](const unik_search::Belief::ConstPtr& m) {
      means[topic][m->measurements_integrated] = m->mean;
      if (topic == "/team/belief") team_latest = m;
    }));
  }
  auto truth_sub = nh.subscribe<unik_search::GroundTruth>(
      "/ground_truth", 1, [&](const unik_search::GroundTruth::ConstPtr& m) { truth = m; });
  ASSERT_TRUE(waitFor([&] { return truth != nullptr; }, 30.0)) << "no ground truth";
  const std::vector<int> targets(truth->targets.begin(), truth->targets.end());
  // The support the belief carries is the method's own rule.
  auto recovered = [&](const unik_search::Belief& belief) {
    return unik::supportMatches(std::vector<int>(belief.support.begin(), belief.support.end()), targets);
  };
  ASSERT_TRUE(waitFor([&] {
    return team_latest && (recovered(*team_latest) || team_latest->measurements_integrated >=
                                                               static_cast<uint32_t>(budget));
  }, timeout_s)) << "neither recovered nor spent the budget in " << timeout_s << " s";
  const uint32_t seen = team_latest->measurements_integrated;

  // The first recovery, exactly: replay the team's integration log.
  const unik::node::EstimatorParams team_params = [] {
    unik::node::ParamReader reader(ros::NodeHandle("/team/estimator"));
    return unik::node::loadEstimatorParams(reader);
  }();
  // The method the launch file asked for is the one the nodes run.
  std::string method = unik::toString(team_params.inference.method);
  test_params.getParam("method", method);
  EXPECT_EQ(unik::toString(team_params.inference.method), method);
  const std::vector<unik_search::Measurement> team_log = integrationLog(nh, "/team", seen);
  ASSERT_EQ(team_log.size(), seen);
  unik::BeliefTracker replay(-1, team_params.team_size, team_params.grid, team_params.sensor.fov,
                                 team_params.inference);
  uint32_t recovered_at = 0;
  for (const auto& msg : team_log) {
    unik::Measurement m;
    unik::node::fromMessage(msg, &m);
    ASSERT_EQ(replay.offer(m, msg.boot_epoch).verdict, unik::Verdict::kAccepted);
    if (unik::fullRecovery(replay.estimator(), targets)) {
      recovered_at = replay.integrated();
      break;
    }
  }
  ASSERT_GE(recovered_at, 1u) << "the team did not recover both targets within " << budget << " measurements";
  EXPECT_LE(recovered_at, static_cast<uint32_t>(budget));

  // The same run in one process, from the parameters the nodes were given.
  unik::node::ParamReader world_reader(ros::NodeHandle("/world"));
  const unik::node::WorldParams world = unik::node::loadWorldParams(world_reader);
  unik::node::ParamReader planner_reader(ros::NodeHandle("/robot_0/planner"));
  const unik::node::PlannerParams planner = unik::node::loadPlannerParams(planner_reader);
  unik::LockstepTeamConfig config;
  config.grid = world.grid;
  config.sensor = world.sensor;
  config.agents = world.agents;
  config.targets = world.targets;
  config.seed = static_cast<uint64_t>(world.seed);
  config.speed_mps = world.speed_mps;
  config.sensing_duration_s = world.sensing_duration_s;
  config.max_measurements = world.max_measurements;
  config.inference = planner.inference;
  config.policy = planner.policy;
  ASSERT_EQ(planner.sensor.fov.max_range_cells, world.sensor.fov.max_range_cells);
  const unik::LockstepTeamResult reference = unik::runLockstepTeam(config);
  ASSERT_TRUE(reference.recovered);
  EXPECT_EQ(recovered_at, reference.measurements) << "the ROS team and the in-process reference of the same seed differ";
  EXPECT_EQ(replay.measurementsPerRobot(), reference.measurements_per_robot);
  EXPECT_GT(reference.measurements_per_robot[0], 0u);
  EXPECT_GT(reference.measurements_per_robot[1], 0u);

  // Both robots heard each other: each integrated the same measurements in
  // the same order as the team, so their beliefs are the team's at every
  // count; those this node received are bit-identical.
  const auto team_order = keys(team_log);
  for (const std::string ns : {"/robot_0", "/robot_1"}) {
    const auto order = keys(integrationLog(nh, ns, seen));
    EXPECT_EQ(order, team_order) << ns << " integrated other measurements or in another order than the team";
  }
  const auto& team = means["/team/belief"];
  for (const std::string robot : {"/robot_0/belief", "/robot_1/belief"}) {
    int compared = 0;
    for (const auto& [count, mean] : means[robot]) {
      if (!team.count(count)) continue;
      EXPECT_EQ(mean, team.at(count)) << robot << " differs from the team's belief after " << count;
      ++compared;
    }
    EXPECT_GE(compared, 1) << robot;
  }
}

}  // namespace
