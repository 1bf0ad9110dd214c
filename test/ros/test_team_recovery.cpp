// A 2-robot team in one master (rostest team_recovery.test: sim_team.launch
// with 2 robots, 2 targets, 8x8): the team's belief recovers both targets
// within the budget, at exactly the measurement the in-process reference of
// the same seed does, and every robot's belief equals the team's at every
// count (sharing works and lockstep keeps the order).
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <unik_search/Belief.h>
#include <unik_search/GroundTruth.h>

#include "ros_test_helpers.hpp"
#include "unik_search/core/estimator.hpp"
#include "unik_search/ros/conversions.hpp"
#include "unik_search/ros/lockstep_sim.hpp"
#include "unik_search/ros/params.hpp"

namespace {

using unik_test::waitFor;

TEST(TeamRecovery, TwoRobotsRecoverTwoTargetsOnEightByEight) {
  ros::NodeHandle nh;
  ros::NodeHandle test_params("~");
  int budget = 0;
  double timeout_s = 0.0;
  ASSERT_TRUE(test_params.getParam("budget", budget));
  ASSERT_TRUE(test_params.getParam("timeout", timeout_s));

  // belief_counts[topic][count] = mean after `count` measurements.
  std::map<std::string, std::map<uint32_t, std::vector<double>>> means;
  std::map<std::string, std::vector<uint32_t>> per_robot;
  unik_search::GroundTruth::ConstPtr truth;
  int recovered_at = -1;
  std::vector<ros::Subscriber> subs;
  for (const std::string topic : {"/team/belief", "/robot_0/belief", "/robot_1/belief"}) {
    subs.push_back(nh.subscribe<unik_search::Belief>(topic, 1000, [&, topic](const unik_search::Belief::ConstPtr& m) {
      means[topic][m->measurements_integrated] = m->mean;
      if (topic == "/team/belief") {
        per_robot[topic] = m->measurements_per_robot;
        if (truth && recovered_at < 0) {
          const Eigen::Map<const Eigen::VectorXd> mean(m->mean.data(), static_cast<Eigen::Index>(m->mean.size()));
          std::vector<int> targets(truth->targets.begin(), truth->targets.end());
          if (unik::fullRecovery(mean, targets)) recovered_at = static_cast<int>(m->measurements_integrated);
        }
      }
    }));
  }
  auto truth_sub = nh.subscribe<unik_search::GroundTruth>(
      "/ground_truth", 1, [&](const unik_search::GroundTruth::ConstPtr& m) { truth = m; });
  ASSERT_TRUE(waitFor([&] { return truth != nullptr; }, 30.0)) << "no ground truth";

  const bool finished = waitFor([&] {
    return recovered_at >= 0 || (means.count("/team/belief") && means["/team/belief"].rbegin()->first >=
                                                                    static_cast<uint32_t>(budget));
  }, timeout_s);
  ASSERT_TRUE(finished) << "neither recovered nor spent the budget in " << timeout_s << " s";
  ASSERT_GE(recovered_at, 1) << "the team did not recover both targets within " << budget << " measurements";
  EXPECT_LE(recovered_at, budget);

  // The same run in one process, from the parameters the nodes were given.
  unik_ros::ParamReader world_reader(ros::NodeHandle("/world"));
  const unik_ros::WorldParams world = unik_ros::loadWorldParams(world_reader);
  unik_ros::ParamReader planner_reader(ros::NodeHandle("/robot_0/planner"));
  const unik_ros::PlannerParams planner = unik_ros::loadPlannerParams(planner_reader);
  unik_ros::LockstepTeamConfig config;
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
  const unik_ros::LockstepTeamResult reference = unik_ros::runLockstepTeam(config);
  ASSERT_TRUE(reference.recovered);
  EXPECT_EQ(static_cast<uint32_t>(recovered_at), reference.measurements)
      << "the ROS team and the in-process reference of the same seed differ";

  // Both robots took part and heard each other: their beliefs equal the
  // team's at every count both reported up to the recovery.
  ASSERT_TRUE(waitFor([&] {
    return means["/robot_0/belief"].count(recovered_at) && means["/robot_1/belief"].count(recovered_at);
  }, 10.0));
  const auto& team = means["/team/belief"];
  const std::vector<uint32_t>& counts = per_robot["/team/belief"];
  ASSERT_EQ(counts.size(), 2u);
  for (const std::string robot : {"/robot_0/belief", "/robot_1/belief"}) {
    int compared = 0;
    for (const auto& [count, mean] : means[robot]) {
      if (count > static_cast<uint32_t>(recovered_at) || !team.count(count)) continue;
      EXPECT_EQ(mean, team.at(count)) << robot << " differs from the team's belief after " << count;
      ++compared;
    }
    EXPECT_GE(compared, recovered_at / 2) << robot;
  }
  EXPECT_GT(reference.measurements_per_robot[0], 0u);
  EXPECT_GT(reference.measurements_per_robot[1], 0u);
}

}  // namespace
