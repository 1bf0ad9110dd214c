// A respawned estimator continues with the same belief (rostest
// estimator_restart.test): one simulated robot whose estimator keeps a
// durable log runs to its budget; the test kills the estimator (SIGKILL, a
// crash) partway. roslaunch respawns it, it reloads its log, and the run
// ends with the belief of every measurement the robot took, each integrated
// once: equal to a reference fed the estimator's integration history, and to
// unik_replay's rebuild from the log, to 1e-9. The planner's replica follows
// the restarted estimator (its decisions never stop, its replica ends with
// every measurement).
#include <sys/types.h>

#include <csignal>
#include <map>
#include <set>
#include <string>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <ros/network.h>
#include <ros/ros.h>
#include <unik_search/Belief.h>
#include <unik_search/GetIntegrated.h>
#include <xmlrpcpp/XmlRpcClient.h>

#include "../ros/ros_test_helpers.hpp"
#include "unik_search/lcm/durable_log.hpp"
#include "unik_search/core/belief_tracker.hpp"
#include "unik_search/ros/conversions.hpp"
#include "unik_search/ros/params.hpp"

namespace {

using unik_test::waitFor;

constexpr double kTolerance = 1e-9;

// The process id of a running node (master lookupNode, then the node's getPid).
int pidOf(const std::string& node) {
  XmlRpc::XmlRpcValue args, result, payload;
  args[0] = ros::this_node::getName();
  args[1] = node;
  if (!ros::master::execute("lookupNode", args, result, payload, true)) return -1;
  std::string host;
  uint32_t port = 0;
  if (!ros::network::splitURI(static_cast<std::string>(payload), host, port)) return -1;
  XmlRpc::XmlRpcClient client(host.c_str(), static_cast<int>(port), "/");
  XmlRpc::XmlRpcValue request, response;
  request[0] = ros::this_node::getName();
  if (!client.execute("getPid", request, response) || response.size() < 3) return -1;
  return static_cast<int>(response[2]);
}

void expectSameBelief(const Eigen::VectorXd& mean, const Eigen::VectorXd& variance,
                      const unik_search::Belief& belief, const std::string& what) {
  ASSERT_EQ(belief.mean.size(), static_cast<size_t>(mean.size()));
  double worst = 0.0;
  for (Eigen::Index i = 0; i < mean.size(); ++i) {
    worst = std::max({worst, std::abs(belief.mean[i] - mean[i]), std::abs(belief.variance[i] - variance[i])});
  }
  EXPECT_LT(worst, kTolerance) << what;
}

TEST(EstimatorRestart, ContinuesWithTheSameBelief) {
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");
  int budget = 0;
  std::string log_path;
  ASSERT_TRUE(private_nh.getParam("budget", budget));
  ASSERT_TRUE(private_nh.getParam("durable_log", log_path));
  unik::node::ParamReader reader(ros::NodeHandle("/robot_0/estimator"));
  ASSERT_TRUE(waitFor([&] { return nh.hasParam("/robot_0/estimator/team_size"); }, 20.0));
  const unik::node::EstimatorParams params = unik::node::loadEstimatorParams(reader);
  ASSERT_EQ(params.durable_log, log_path);

  unik_search::Belief::ConstPtr belief;
  std::set<std::string> belief_publishers;
  ros::Subscriber belief_sub = nh.subscribe<unik_search::Belief>(
      "/robot_0/belief", 100, [&](const ros::MessageEvent<const unik_search::Belief>& event) {
        belief = event.getConstMessage();
        belief_publishers.insert(event.getPublisherName());
      });
  std::map<std::string, std::string> planner;
  ros::Subscriber diagnostics_sub = nh.subscribe<diagnostic_msgs::DiagnosticArray>(
      "/diagnostics", 100, [&](const diagnostic_msgs::DiagnosticArray::ConstPtr& m) {
        for (const auto& status : m->status) {
          if (status.name.find("planning") == std::string::npos) continue;
          planner.clear();
          for (const auto& kv : status.values) planner[kv.key] = kv.value;
        }
      });
  ros::ServiceClient history = nh.serviceClient<unik_search::GetIntegrated>("/robot_0/integrated_log");

  // Partway through the run: crash the estimator.
  const uint32_t kill_at = static_cast<uint32_t>(budget / 3);
  ASSERT_TRUE(waitFor([&] { return belief && belief->measurements_integrated >= kill_at; }, 60.0))
      << "the robot did not start measuring";
  unik_search::GetIntegrated before;
  ASSERT_TRUE(history.call(before));
  const int pid = pidOf("/robot_0/estimator");
  ASSERT_GT(pid, 0) << "cannot find the estimator's process";
  ASSERT_EQ(kill(pid, SIGKILL), 0);
  const uint32_t integrated_at_kill = before.response.total;

  // Respawned, it reloads the log; the robot goes on to its budget.
  ASSERT_TRUE(waitFor([&] { return belief && belief->measurements_integrated >= static_cast<uint32_t>(budget); },
                      90.0))
      << "the run did not complete after the restart (belief of "
      << (belief ? belief->measurements_integrated : 0) << " measurements)";
  ASSERT_TRUE(waitFor([&] { return pidOf("/robot_0/estimator") > 0 && pidOf("/robot_0/estimator") != pid; }, 10.0));
  unik_search::GetIntegrated after;
  ASSERT_TRUE(waitFor([&] { return history.call(after) && after.response.total >= static_cast<uint32_t>(budget); },
                      10.0));
  EXPECT_NE(after.response.estimator_epoch, before.response.estimator_epoch) << "the estimator did not restart";
  EXPECT_GE(integrated_at_kill, kill_at);
  EXPECT_LT(integrated_at_kill, static_cast<uint32_t>(budget)) << "killed after the run";

  // Every measurement the robot took, each once, in the history of the new run.
  ASSERT_EQ(after.response.measurements.size(), static_cast<size_t>(budget));
  std::set<uint64_t> sequences;
  for (const auto& m : after.response.measurements) {
    EXPECT_EQ(m.robot_id, 0);
    EXPECT_TRUE(sequences.insert(m.sequence).second) << "sequence " << m.sequence << " integrated twice";
  }
  EXPECT_EQ(*sequences.rbegin(), static_cast<uint64_t>(budget - 1));
  // Those integrated before the crash come first, in their order.
  for (uint32_t i = 0; i < integrated_at_kill && i < before.response.measurements.size(); ++i) {
    EXPECT_EQ(after.response.measurements[i].sequence, before.response.measurements[i].sequence) << "index " << i;
  }

  // The final belief is the reference's: the history integrated in order.
  unik::BeliefTracker reference(params.robot_id, params.team_size, params.grid, params.sensor.fov,
                                    params.inference);
  for (const auto& msg : after.response.measurements) {
    unik::Measurement m;
    unik::node::fromMessage(msg, &m);
    ASSERT_EQ(reference.offer(m, msg.boot_epoch).verdict, unik::Verdict::kAccepted);
  }
  ASSERT_TRUE(waitFor([&] { return belief->measurements_integrated == static_cast<uint32_t>(budget); }, 5.0));
  expectSameBelief(reference.estimator().mean(), reference.estimator().varianceDiagonal(), *belief,
                   "belief against the reference fed the estimator's history");
  // ... and what the durable log rebuilds.
  unik::team::LogContents log;
  std::string error;
  ASSERT_TRUE(unik::team::readDurableLog(log_path, nullptr, &log, &error)) << error;
  EXPECT_EQ(log.measurements.size(), static_cast<size_t>(budget));
  const std::unique_ptr<unik::Estimator> rebuilt = unik::team::rebuildEstimator(log);
  expectSameBelief(rebuilt->mean(), rebuilt->varianceDiagonal(), *belief, "belief against the durable log");
  EXPECT_GE(belief_publishers.size(), 1u);

  // The planner's replica caught up with the restarted estimator.
  EXPECT_TRUE(waitFor([&] { return planner.count("replica measurements") &&
                                   planner["replica measurements"] == std::to_string(budget); }, 10.0))
      << "planner replica: " << (planner.count("replica measurements") ? planner["replica measurements"] : "?");
  std::remove(log_path.c_str());
}

}  // namespace
