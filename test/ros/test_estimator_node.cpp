// estimator_node under duplicated, reordered and malformed delivery (rostest
// estimator.test): each measurement is integrated exactly once, malformed ones
// are counted and warned about (rate-limited, naming the reason), and the
// node keeps integrating.
#include <algorithm>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Log.h>
#include <unik_search/Belief.h>
#include <unik_search/GetIntegrated.h>
#include <unik_search/IntegratedMeasurement.h>

#include "ros_test_helpers.hpp"
#include "unik_search/core/sensor.hpp"
#include "unik_search/core/team_sim.hpp"
#include "unik_search/core/belief_tracker.hpp"
#include "unik_search/ros/conversions.hpp"
#include "unik_search/ros/params.hpp"

namespace {

using unik_test::waitFor;

constexpr int kTeam = 3;

class EstimatorIntake : public ::testing::Test {
 protected:
  void SetUp() override {
    unik::node::ParamReader reader(ros::NodeHandle("/robot_0/estimator"));
    ASSERT_TRUE(waitFor([&] { return ros::NodeHandle().hasParam("/robot_0/estimator/team_size"); }, 10.0));
    params_ = unik::node::loadEstimatorParams(reader);
    ASSERT_EQ(params_.team_size, kTeam);
    own_ = nh_.advertise<unik_search::Measurement>("/robot_0/measurements", 1000);
    team_ = nh_.advertise<unik_search::Measurement>("/robot_0/team_measurements", 1000);
    belief_sub_ = nh_.subscribe<unik_search::Belief>(
        "/robot_0/belief", 100, [this](const unik_search::Belief::ConstPtr& m) { belief_ = m; });
    stream_sub_ = nh_.subscribe<unik_search::IntegratedMeasurement>(
        "/robot_0/integrated_measurements", 1000,
        [this](const unik_search::IntegratedMeasurement::ConstPtr& m) { stream_.push_back(*m); });
    rosout_sub_ = nh_.subscribe<rosgraph_msgs::Log>("/rosout", 1000, [this](const rosgraph_msgs::Log::ConstPtr& m) {
      if (m->name == "/robot_0/estimator" && m->level == rosgraph_msgs::Log::WARN) warnings_.push_back(m->msg);
    });
    diagnostics_sub_ = nh_.subscribe<diagnostic_msgs::DiagnosticArray>(
        "/diagnostics", 100, [this](const diagnostic_msgs::DiagnosticArray::ConstPtr& m) {
          for (const auto& status : m->status) {
            if (status.name.find("measurement intake") == std::string::npos) continue;
            std::map<std::string, std::string> values;
            for (const auto& kv : status.values) values[kv.key] = kv.value;
            diagnostics_ = values;
          }
        });
    ASSERT_TRUE(unik_test::waitForSubscribers(own_, 1, 20.0));
    ASSERT_TRUE(unik_test::waitForSubscribers(team_, 1, 20.0));
    ASSERT_TRUE(waitFor([&] { return stream_sub_.getNumPublishers() > 0; }, 20.0));
    ASSERT_TRUE(waitFor([&] { return belief_ != nullptr; }, 20.0)) << "no initial (latched) belief";
    EXPECT_EQ(belief_->measurements_integrated, 0u);
  }

  unik_search::Measurement message(const unik::Measurement& m) {
    unik_search::Measurement msg;
    EXPECT_TRUE(unik::node::toMessage(m, params_.grid, &msg));
    msg.header.stamp = ros::Time::now();
    return msg;
  }

  ros::NodeHandle nh_;
  unik::node::EstimatorParams params_;
  ros::Publisher own_;
  ros::Publisher team_;
  ros::Subscriber belief_sub_;
  ros::Subscriber stream_sub_;
  ros::Subscriber rosout_sub_;
  ros::Subscriber diagnostics_sub_;
  unik_search::Belief::ConstPtr belief_;
  std::vector<unik_search::IntegratedMeasurement> stream_;
  std::vector<std::string> warnings_;
  std::map<std::string, std::string> diagnostics_;
};

TEST_F(EstimatorIntake, IntegratesEachMeasurementOnceAndSurvivesMalformedOnes) {
  // Five measurements per robot; the last of robots 0 and 1 are sent last,
  // one on each topic, so that their arrival shows everything before it on
  // that topic was handled.
  unik::Rng rng(21);
  const unik::World world = unik::World::random(params_.grid, 3, rng);
  const unik::SimulatedSensor sensor(world, params_.sensor);
  const unik::ActionSet actions(params_.grid, params_.sensor.fov);
  std::vector<std::vector<unik::Measurement>> by_robot(kTeam);
  for (int j = 0; j < kTeam; ++j) {
    for (uint64_t s = 0; s < 5; ++s) by_robot[j].push_back(sensor.sense(unik::randomAction(actions, rng), j, s, rng));
  }
  std::vector<unik::Measurement> team_first;  // robots' sequences 0..3, shuffled
  for (int j = 0; j < kTeam; ++j) team_first.insert(team_first.end(), by_robot[j].begin(), by_robot[j].begin() + 4);
  for (size_t i = team_first.size() - 1; i > 0; --i) std::swap(team_first[i], team_first[rng.uniformInt(i + 1)]);

  auto spoiled = [&](int robot, uint64_t sequence, void (*spoil)(unik::Measurement&)) {
    unik::Measurement m = sensor.sense(unik::randomAction(actions, rng), robot, sequence, rng);
    spoil(m);
    return m;
  };
  const std::vector<unik::Measurement> malformed{
      spoiled(1, 90, [](unik::Measurement& m) { m.y[0] = std::nan(""); }),
      spoiled(2, 91, [](unik::Measurement& m) { m.ranges[0] = std::nan(""); }),
      spoiled(2, 92, [](unik::Measurement& m) { m.cells[0] = 64; }),
      spoiled(1, 93, [](unik::Measurement& m) { m.ranges.pop_back(); }),
      spoiled(7, 94, [](unik::Measurement&) {}),
  };
  // Only a message can carry a heading the core type cannot publish.
  unik_search::Measurement bad_heading = message(spoiled(0, 95, [](unik::Measurement&) {}));
  bad_heading.action.heading = 6;

  // /rosout is not latched: probe with other reasons until a warning comes
  // through, so that the warnings below cannot be lost to a late connection.
  int probes = 0;
  const std::vector<std::pair<const char*, void (*)(unik::Measurement&)>> probe_kinds{
      {"empty", [](unik::Measurement& m) { m.cells.clear(); m.y.clear(); m.ranges.clear(); }},
      {"value_out_of_range", [](unik::Measurement& m) { m.y[0] = 2.0; }},
      {"bad_range", [](unik::Measurement& m) { m.ranges[0] = -1.0; }}};
  bool heard = false;
  for (const auto& [reason, spoil] : probe_kinds) {
    team_.publish(message(spoiled(2, 80 + probes, spoil)));
    ++probes;
    const std::string needle = std::string(": ") + reason + ":";
    heard = waitFor([&] {
      return std::any_of(warnings_.begin(), warnings_.end(),
                         [&](const std::string& w) { return w.find(needle) != std::string::npos; });
    }, 5.0);
    if (heard) break;
  }
  ASSERT_TRUE(heard) << "no warning of estimator_node reached /rosout";

  // Own topic: robot 0's first four reordered, all again, then its fifth.
  for (int s : {2, 0, 3, 1, 0, 1, 2, 3}) own_.publish(message(by_robot[0][s]));
  // Team topic: the 12 (robot 0's are echoes), some again, the malformed, then robot 1's fifth.
  for (const auto& m : team_first) team_.publish(message(m));
  for (int i : {3, 7, 1, 11, 5}) team_.publish(message(team_first[i]));
  for (const auto& m : malformed) team_.publish(message(m));
  team_.publish(bad_heading);
  team_.publish(message(by_robot[2][4]));
  own_.publish(message(by_robot[0][4]));
  team_.publish(message(by_robot[1][4]));

  ASSERT_TRUE(waitFor([&] { return belief_ && belief_->measurements_integrated >= 15; }, 20.0))
      << "integrated " << (belief_ ? belief_->measurements_integrated : 0) << " of 15";
  ASSERT_TRUE(waitFor([&] { return stream_.size() >= 15; }, 10.0));
  // It kept running and integrated the measurements sent after the malformed ones.
  EXPECT_EQ(belief_->measurements_integrated, 15u);
  EXPECT_EQ(belief_->measurements_per_robot, (std::vector<uint32_t>{5, 5, 5}));
  EXPECT_EQ(belief_->robots_heard, 3u);

  // The stream: indices 0..14, each (robot, sequence) once.
  std::set<std::pair<int, uint64_t>> keys;
  for (size_t i = 0; i < stream_.size(); ++i) {
    EXPECT_EQ(stream_[i].index, i);
    EXPECT_EQ(stream_[i].estimator_epoch, stream_[0].estimator_epoch);
    EXPECT_TRUE(keys.emplace(stream_[i].measurement.robot_id, stream_[i].measurement.sequence).second)
        << "robot " << stream_[i].measurement.robot_id << " sequence " << stream_[i].measurement.sequence
        << " integrated twice";
  }
  EXPECT_EQ(keys.size(), 15u);
  for (int j = 0; j < kTeam; ++j) {
    for (uint64_t s = 0; s < 5; ++s) EXPECT_TRUE(keys.count({j, s})) << "robot " << j << " sequence " << s;
  }

  // The belief is exactly that of the 15 in the order the node integrated them.
  unik::BeliefTracker reference(0, kTeam, params_.grid, params_.sensor.fov, params_.inference);
  for (const auto& entry : stream_) {
    unik::Measurement m;
    unik::node::fromMessage(entry.measurement, &m);
    ASSERT_EQ(reference.offer(m, 0).verdict, unik::Verdict::kAccepted);
  }
  const Eigen::VectorXd mean = reference.estimator().mean();
  ASSERT_EQ(belief_->mean.size(), static_cast<size_t>(mean.size()));
  for (Eigen::Index i = 0; i < mean.size(); ++i) EXPECT_EQ(belief_->mean[i], mean[i]) << "cell " << i;
  // The support is the method's own rule (occupancy: p >= 0.5; the others: max / 2).
  EXPECT_EQ(std::vector<int>(belief_->support.begin(), belief_->support.end()), reference.estimator().support());

  // The history service replays the same order.
  ros::ServiceClient log = nh_.serviceClient<unik_search::GetIntegrated>("/robot_0/integrated_log");
  unik_search::GetIntegrated all;
  ASSERT_TRUE(log.call(all));
  EXPECT_EQ(all.response.total, 15u);
  EXPECT_EQ(all.response.first_index, 0u);
  EXPECT_EQ(all.response.estimator_epoch, stream_[0].estimator_epoch);
  ASSERT_EQ(all.response.measurements.size(), 15u);
  for (size_t i = 0; i < 15; ++i) EXPECT_EQ(all.response.measurements[i].sequence, stream_[i].measurement.sequence);
  unik_search::GetIntegrated part;
  part.request.from_index = 13;
  part.request.max_count = 1;
  ASSERT_TRUE(log.call(part));
  ASSERT_EQ(part.response.measurements.size(), 1u);
  EXPECT_EQ(part.response.first_index, 13u);
  EXPECT_EQ(part.response.measurements[0].robot_id, stream_[13].measurement.robot_id);
  part.request.from_index = 99;
  ASSERT_TRUE(log.call(part));
  EXPECT_TRUE(part.response.measurements.empty());
  EXPECT_EQ(part.response.first_index, 15u);

  // Counted: robot 0's 12 copies hold 8 duplicates, plus 5 resends.
  ASSERT_TRUE(waitFor([&] { return diagnostics_["integrated"] == "15"; }, 10.0)) << "no diagnostics";
  EXPECT_EQ(diagnostics_["duplicates"], "13");
  EXPECT_EQ(diagnostics_["rejected"], std::to_string(6 + probes));
  EXPECT_EQ(diagnostics_["rejected non_finite"], "2");
  EXPECT_EQ(diagnostics_["rejected cell_off_grid"], "1");
  EXPECT_EQ(diagnostics_["rejected length_mismatch"], "1");
  EXPECT_EQ(diagnostics_["rejected unknown_robot"], "1");
  EXPECT_EQ(diagnostics_["rejected bad_action"], "1");
  // The stopping rule's state beside the counts (issue 18).
  ASSERT_TRUE(diagnostics_.count("P(done)")) << "no P(done) in /diagnostics";
  EXPECT_NEAR(std::stod(diagnostics_["P(done)"]), belief_->probability_done, 1e-5);
  EXPECT_EQ(diagnostics_["declared"], belief_->declared ? "True" : "False");
  EXPECT_EQ(diagnostics_["declared at"], std::to_string(belief_->measurements_at_declaration));

  // Warned once per reason (warn_period is 60 s: the second NaN is only counted).
  const std::vector<std::string> reasons{"non_finite", "cell_off_grid", "length_mismatch", "unknown_robot",
                                         "bad_action"};
  auto warned = [&](const std::string& reason) {
    return std::count_if(warnings_.begin(), warnings_.end(),
                         [&](const std::string& w) { return w.find(": " + reason + ":") != std::string::npos; });
  };
  ASSERT_TRUE(waitFor([&] { return warned("bad_action") > 0; }, 10.0)) << "no warning for the last malformed one";
  for (const std::string& reason : reasons) EXPECT_EQ(warned(reason), 1) << reason;
  for (const std::string& w : warnings_) {
    if (w.find("non_finite") != std::string::npos) {
      EXPECT_NE(w.find("robot 1, sequence 90"), std::string::npos) << w;
      EXPECT_NE(w.find("row 0"), std::string::npos) << w;
    }
  }
}

}  // namespace
