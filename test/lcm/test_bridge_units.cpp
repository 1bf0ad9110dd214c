// The pieces of lcm_bridge_node and of the estimator's durable log that need
// no ROS master: message <-> team conversions, the hand-off bookkeeping, the
// estimator configuration a log records, and the journal's reload.
#include <sys/stat.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "lcm_test_util.hpp"
#include "unik_search/lcm/ros/delivery_tracker.hpp"
#include "unik_search/ros/conversions.hpp"
#include "unik_search/lcm/ros/durable_log_journal.hpp"

namespace unik::node {
namespace {

namespace fs = std::filesystem;
using unik::team::TeamMeasurement;

unik_search::Measurement message(int robot, uint64_t epoch, uint64_t sequence) {
  unik_search::Measurement msg;
  msg.robot_id = robot;
  msg.boot_epoch = epoch;
  msg.sequence = sequence;
  msg.action.cell = 3;
  msg.action.heading = 1;
  msg.cells = {4, 5};
  msg.y = {0.25, 0.75};
  msg.ranges = {1.0, 2.0};
  return msg;
}

TEST(TeamConversions, RoundTripKeepsTheTeamIdentityAndTime) {
  unik_search::Measurement msg = message(2, 1797000000123456ULL, 41);
  msg.header.stamp.fromNSec(1797000000987654000ULL);
  const TeamMeasurement tm = toRecord(msg);
  EXPECT_EQ(tm.measurement.agent_id, 2);
  EXPECT_EQ(tm.boot_epoch, 1797000000123456);
  EXPECT_EQ(tm.measurement.sequence, 41u);
  EXPECT_EQ(tm.sender_utime, 1797000000987654);
  EXPECT_EQ(tm.measurement.cells, (std::vector<int>{4, 5}));
  unik::GridGeometry grid;
  grid.width = grid.height = 8;
  unik_search::Measurement back;
  ASSERT_TRUE(toMessage(tm, grid, &back));
  EXPECT_EQ(back.boot_epoch, msg.boot_epoch);
  EXPECT_EQ(back.sequence, msg.sequence);
  EXPECT_EQ(back.header.stamp, msg.header.stamp);
  EXPECT_EQ(back.y, msg.y);
  EXPECT_EQ(back.ranges, msg.ranges);
  EXPECT_EQ(back.action.cell, 3);
  EXPECT_DOUBLE_EQ(back.action.pose.position.x, 3.5 * grid.cell_size_m);  // the cell's centre
  // An unstamped message (epoch 0, no time) stays unstamped.
  const TeamMeasurement unstamped = toRecord(message(1, 0, 0));
  EXPECT_EQ(unstamped.boot_epoch, 0);
  EXPECT_EQ(unstamped.sender_utime, 0);
  // An epoch beyond int64 becomes negative: the team link refuses it by name.
  EXPECT_LT(toRecord(message(1, ~0ULL, 0)).boot_epoch, 0);
  // An action off the grid cannot become a message.
  TeamMeasurement off = tm;
  off.measurement.action.cell = 64;
  EXPECT_FALSE(toMessage(off, grid, &back));
}

TEST(DeliveryTracker, HandsOverAgainWhatWasNotAcknowledgedOldestFirst) {
  DeliveryTracker tracker(3);
  EXPECT_TRUE(tracker.add(message(1, 5, 0), 10.0));
  EXPECT_TRUE(tracker.add(message(2, 5, 0), 10.5));
  EXPECT_TRUE(tracker.add(message(1, 5, 1), 11.0));
  EXPECT_FALSE(tracker.add(message(1, 5, 2), 11.0)) << "over capacity";
  EXPECT_EQ(tracker.untracked(), 1u);
  EXPECT_TRUE(tracker.add(message(1, 5, 0), 10.2)) << "again: its time is renewed";
  EXPECT_EQ(tracker.pending(), 3u);

  tracker.acknowledge(keyOf(message(2, 5, 0)));
  tracker.acknowledge(keyOf(message(2, 5, 0)));  // twice: harmless
  tracker.acknowledge(keyOf(message(3, 5, 9)));  // never handed over: ignored
  EXPECT_EQ(tracker.acknowledged(), 1u);
  EXPECT_EQ(tracker.pending(), 2u);

  EXPECT_TRUE(tracker.due(10.9, 1.0, 10).empty()) << "nothing is a period old yet";
  std::vector<unik_search::Measurement> due = tracker.due(12.1, 1.0, 10);
  ASSERT_EQ(due.size(), 2u);
  EXPECT_EQ(due[0].sequence, 0u);  // handed over at 10.2
  EXPECT_EQ(due[1].sequence, 1u);  // at 11.0
  EXPECT_TRUE(tracker.due(12.5, 1.0, 10).empty()) << "just handed over again";
  EXPECT_EQ(tracker.due(13.2, 1.0, 1).size(), 1u) << "at most max";
  EXPECT_EQ(tracker.handedAgain(), 3u);
  // Epochs tell runs apart.
  EXPECT_FALSE(keyOf(message(1, 5, 0)) == keyOf(message(1, 6, 0)));
}

EstimatorParams estimatorParams(const fs::path& log) {
  EstimatorParams p;
  p.robot_id = 1;
  p.team_size = 3;
  p.grid.width = p.grid.height = 10;
  p.durable_log = log.string();
  p.durable_log_sync = false;
  return p;
}

// Robot 1's own key file (its test key) and the mission's roster (the test
// robots' keys, tagged with the team key in team_key_path), next to the key.
void writeRobotKeyAndRoster(const fs::path& team_key_path, const unik::team::Mission& mission, EstimatorParams* p) {
  std::string error;
  unik::team::TeamKey team_key;
  ASSERT_TRUE(unik::team::TeamKey::load(team_key_path.string(), &team_key, &error)) << error;
  const fs::path robot_key = team_key_path.parent_path() / "robot_1.key";
  const fs::path roster = team_key_path.parent_path() / "roster";
  fs::remove(robot_key);
  fs::remove(roster);
  const auto seed = unik::team::testing::testRobotSeed(1);
  ASSERT_TRUE(unik::team::writeNewPrivateFile(
      robot_key.string(), unik::team::toHex(seed.data(), seed.size()) + "\n", &error)) << error;
  ASSERT_TRUE(unik::team::Roster::generate(roster.string(), unik::team::testing::testRoster(mission), team_key,
                                           mission, unik::team::testing::testAuthorityKey(), &error)) << error;
  p->durable_log_robot_key_file = robot_key.string();
  p->durable_log_roster_file = roster.string();
}

class JournalTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("unik_bridge_units_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  // Robot 1's estimator with a signed durable log in dir_: a fresh team key,
  // a mission of the test authority, robot 1's key and the roster.
  void signedJournal(unik::team::TeamKey* team_key, unik::team::Mission* mission, EstimatorParams* params) {
    std::string error;
    fs::create_directories(dir_);
    const fs::path key = dir_ / "team.key";
    ASSERT_TRUE(unik::team::TeamKey::generate(key.string(), &error)) << error;
    ASSERT_TRUE(unik::team::TeamKey::load(key.string(), team_key, &error)) << error;
    *mission = unik::team::Mission::fresh(1797000000000000, 3600.0,
                                          unik::team::testing::testAuthorityKey().publicKey());
    ASSERT_TRUE(unik::team::Mission::generate((dir_ / "mission").string(), *mission, &error)) << error;
    *params = estimatorParams(dir_ / "robot_1.lcmlog");
    params->durable_log_key_file = key.string();
    params->durable_log_mission_file = (dir_ / "mission").string();
    writeRobotKeyAndRoster(key, *mission, params);
  }
  fs::path dir_;
};

TEST(EstimatorConfig, RecordsWhatRebuildsTheEstimator) {
  EstimatorParams p = estimatorParams("x.lcmlog");
  p.inference.method = unik::InferenceMethod::kLu;
  p.inference.params.unik.prior_variance = 2.5;
  const unik::team::EstimatorConfig c = estimatorConfig(p);
  EXPECT_EQ(c.robot_id, 1);
  EXPECT_EQ(c.team_size, 3);
  EXPECT_EQ(c.inference, unik::InferenceMethod::kLu);
  EXPECT_EQ(c.max_rows, unik::ActionSet(p.grid, p.sensor.fov).maxFovSize());
  EXPECT_EQ(c.params.unik.prior_variance, 2.5);
  EXPECT_TRUE(c.validate().empty()) << c.validate();
  p.robot_id = -1;
  EXPECT_THROW(estimatorConfig(p), ParamError) << "an observer keeps no log";
}

TEST_F(JournalTest, JournalReloadsWhatItAppendedInOrder) {
  const fs::path log = dir_ / "nested" / "robot_1.lcmlog";
  const EstimatorParams params = estimatorParams(log);
  const unik::team::testing::Scene scene;
  unik::Rng rng(8);
  std::vector<unik_search::Measurement> written;
  {
    std::vector<TeamMeasurement> existing;
    std::vector<std::string> warnings;
    DurableLogJournal journal(params, &existing, &warnings);  // creates the folders
    EXPECT_TRUE(existing.empty());
    for (int i = 0; i < 6; ++i) {
      const int robot = i % 3;
      unik_search::Measurement msg;
      ASSERT_TRUE(unik::node::toMessage(scene.sense(robot, static_cast<uint64_t>(i / 3), rng), params.grid, &msg));
      msg.boot_epoch = robot == 0 ? 0 : 1000 + static_cast<uint64_t>(robot);
      msg.header.stamp.fromNSec(1797000000000000000ULL + static_cast<uint64_t>(i) * 1000);
      std::string error;
      ASSERT_TRUE(journal.append(toRecord(msg), &error)) << error;
      written.push_back(msg);
    }
    EXPECT_EQ(journal.appended(), 6u);
    EXPECT_FALSE(journal.signedLog());
  }
  std::vector<TeamMeasurement> existing;
  std::vector<std::string> warnings;
  DurableLogJournal reopened(params, &existing, &warnings);
  EXPECT_TRUE(warnings.empty());
  ASSERT_EQ(existing.size(), written.size());
  for (size_t i = 0; i < written.size(); ++i) {
    EXPECT_EQ(existing[i].measurement.agent_id, written[i].robot_id);
    EXPECT_EQ(existing[i].boot_epoch, static_cast<int64_t>(written[i].boot_epoch));
    EXPECT_EQ(existing[i].measurement.sequence, written[i].sequence);
    EXPECT_EQ(existing[i].measurement.y, written[i].y);
    EXPECT_EQ(existing[i].measurement.ranges, written[i].ranges);
    EXPECT_EQ(existing[i].sender_utime, static_cast<int64_t>(written[i].header.stamp.toNSec() / 1000));
  }
}

// Issue 14, finding 7: robot 1's signed journal holds its own measurements
// signed with its own key and teammates' as the packets their robots signed
// (handed over by the bridge in signed_packet); it cannot sign for them.
TEST_F(JournalTest, ASignedJournalKeepsTeammatesOriginalSignedPackets) {
  std::string error;
  unik::team::TeamKey team_key;
  unik::team::Mission mission;
  EstimatorParams params;
  ASSERT_NO_FATAL_FAILURE(signedJournal(&team_key, &mission, &params));
  // The teammates, as their own bridges sign.
  const unik::team::Authenticator robot0(team_key, mission, unik::team::testing::testRoster(mission),
                                         {{0, unik::team::testing::testRobotKey(0)}});
  const unik::team::testing::Scene scene;
  unik::Rng rng(8);
  std::vector<std::vector<uint8_t>> teammates_packets;
  {
    std::vector<TeamMeasurement> existing;
    std::vector<std::string> warnings;
    DurableLogJournal journal(params, &existing, &warnings);
    ASSERT_TRUE(journal.signedLog());
    for (uint64_t seq = 0; seq < 2; ++seq) {
      unik_search::Measurement own, teammate;
      ASSERT_TRUE(unik::node::toMessage(scene.sense(1, seq, rng), params.grid, &own));
      own.header.stamp.fromNSec(1797000000000000000ULL);
      ASSERT_TRUE(journal.append(toRecord(own), &error)) << error;
      const TeamMeasurement tm{scene.sense(0, seq, rng), 1000, 1797000000000000};
      ASSERT_TRUE(unik::node::toMessage(tm, params.grid, &teammate));
      EXPECT_FALSE(journal.append(toRecord(teammate), &error)) << "a teammate's measurement without its signed packet";
      EXPECT_NE(error.find("without its signed packet"), std::string::npos) << error;
      teammate.signed_packet = unik::team::testing::signedMeasurement(tm, robot0);
      if (seq == 1) {  // the packet of the previous measurement: refused
        unik_search::Measurement mismatched = teammate;
        mismatched.signed_packet = teammates_packets.back();
        EXPECT_FALSE(journal.append(toRecord(mismatched), &error));
        EXPECT_NE(error.find("signed packet of another measurement"), std::string::npos) << error;
      }
      ASSERT_TRUE(journal.append(toRecord(teammate), &error)) << error;
      teammates_packets.push_back(teammate.signed_packet);
    }
    EXPECT_EQ(journal.appended(), 4u);
    EXPECT_EQ(journal.failures(), 3u);
  }
  // Read with robot 1's credentials: every event verifies; teammates' bytes unchanged.
  const unik::team::Authenticator robot1(team_key, mission, unik::team::testing::testRoster(mission),
                                         {{1, unik::team::testing::testRobotKey(1)}});
  unik::team::LogContents log;
  ASSERT_TRUE(unik::team::readDurableLog(params.durable_log, &robot1, &log, &error)) << error;
  EXPECT_EQ(log.skipped, 0);
  ASSERT_EQ(log.packets.size(), 4u);
  EXPECT_EQ(log.packets[1], teammates_packets[0]);
  EXPECT_EQ(log.packets[3], teammates_packets[1]);
  std::vector<TeamMeasurement> existing;
  std::vector<std::string> warnings;
  DurableLogJournal reopened(params, &existing, &warnings);
  EXPECT_EQ(existing.size(), 4u);
  EXPECT_TRUE(warnings.empty()) << warnings.front();
}

// Issue 19: the estimator's journal writes the log's signed end record when
// it is destroyed (the node stopping cleanly); a copy taken before, the
// log as a crash leaves it, has none, and a restarted estimator's journal
// takes it all the same (unik_replay would refuse it without
// --allow-truncated).
TEST_F(JournalTest, ASignedJournalEndsAtShutdownAndARestartTakesItWithoutEnd) {
  std::string error;
  unik::team::TeamKey team_key;
  unik::team::Mission mission;
  EstimatorParams params;
  ASSERT_NO_FATAL_FAILURE(signedJournal(&team_key, &mission, &params));
  const fs::path crashed = dir_ / "crashed.lcmlog";
  const unik::team::testing::Scene scene;
  unik::Rng rng(8);
  {
    std::vector<TeamMeasurement> existing;
    std::vector<std::string> warnings;
    DurableLogJournal journal(params, &existing, &warnings);
    for (uint64_t seq = 0; seq < 3; ++seq) {
      unik_search::Measurement own;
      ASSERT_TRUE(unik::node::toMessage(scene.sense(1, seq, rng), params.grid, &own));
      own.header.stamp.fromNSec(1797000000000000000ULL);
      ASSERT_TRUE(journal.append(toRecord(own), &error)) << error;
    }
    fs::copy_file(params.durable_log, crashed);  // what a SIGKILL now would leave
  }
  const unik::team::Authenticator robot1(team_key, mission, unik::team::testing::testRoster(mission),
                                         {{1, unik::team::testing::testRobotKey(1)}});
  unik::team::LogContents log;
  ASSERT_TRUE(unik::team::readDurableLog(params.durable_log, &robot1, &log, &error)) << error;
  EXPECT_TRUE(log.ended) << "the journal's destructor writes the end record";
  EXPECT_EQ(log.verified_measurements, 3);
  ASSERT_TRUE(unik::team::readDurableLog(crashed.string(), &robot1, &log, &error)) << error;
  EXPECT_FALSE(log.ended);
  EXPECT_EQ(log.verified_measurements, 0);
  params.durable_log = crashed.string();
  std::vector<TeamMeasurement> existing;
  std::vector<std::string> warnings;
  DurableLogJournal restarted(params, &existing, &warnings);
  EXPECT_EQ(existing.size(), 3u);
  EXPECT_TRUE(warnings.empty()) << warnings.front();
}

TEST_F(JournalTest, JournalRefusesAnotherConfigurationsLogAndALooseKey) {
  const fs::path log = dir_ / "robot_1.lcmlog";
  std::vector<TeamMeasurement> existing;
  std::vector<std::string> warnings;
  { DurableLogJournal journal(estimatorParams(log), &existing, &warnings); }
  EstimatorParams other = estimatorParams(log);
  other.grid.width = 12;
  try {
    DurableLogJournal journal(other, &existing, &warnings);
    ADD_FAILURE() << "opened a log of a 10x10 estimator for a 12x10 one";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("grid_width"), std::string::npos) << e.what();
  }
  const fs::path key = dir_ / "team.key";
  std::string error;
  ASSERT_TRUE(unik::team::TeamKey::generate(key.string(), &error)) << error;
  EstimatorParams keyed = estimatorParams(dir_ / "signed.lcmlog");
  keyed.durable_log_key_file = key.string();
  const fs::path mission = dir_ / "mission";
  const unik::team::Mission fresh =
      unik::team::Mission::fresh(1700000000000000, 3600.0, unik::team::testing::testAuthorityKey().publicKey());
  ASSERT_TRUE(unik::team::Mission::generate(mission.string(), fresh, &error)) << error;
  keyed.durable_log_mission_file = mission.string();
  writeRobotKeyAndRoster(key, fresh, &keyed);
  ::chmod(key.c_str(), 0644);
  try {
    DurableLogJournal journal(keyed, &existing, &warnings);
    ADD_FAILURE() << "accepted a world-readable key";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("key_file"), std::string::npos) << e.what();
  }
  ::chmod(key.c_str(), 0600);
  DurableLogJournal journal(keyed, &existing, &warnings);
  EXPECT_TRUE(journal.signedLog());
}

}  // namespace
}  // namespace unik::node
