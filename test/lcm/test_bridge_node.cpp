// lcm_bridge_node as a process (rostest bridge_node.test), without a network:
// its LCM URL is a file:// log (LCM's log provider plays it as if received)
// holding a teammate's signed heartbeats and measurements, replays, forgeries,
// a robot from outside the team and garbage. The node hands the teammate's
// measurements to team_measurements once each (with their boot epoch), hands
// them over again until the estimator's stream shows them integrated, counts
// every rejected packet by reason on /diagnostics with the LCM version, and
// marks the teammate STALE once it falls silent. Own measurements are taken
// from `measurements` and from the estimator's stream, others' refused.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <lcm/eventlog.h>
#include <lcm/lcm_version.h>
#include <ros/ros.h>
#include <unik_search/IntegratedMeasurement.h>
#include <unik_search/Measurement.h>

#include "../ros/ros_test_helpers.hpp"
#include "lcm_test_util.hpp"
#include "unik_search/lcm/auth.hpp"
#include "unik_search/lcm/conversions.hpp"
#include "unik_search/lcm/team_link.hpp"
#include "unik_search/ros/conversions.hpp"
#include "unik_search/lcm/ros/durable_log_journal.hpp"

extern char** environ;

namespace {

namespace fs = std::filesystem;
using namespace unik::team;
namespace util = unik::team::testing;
using unik_test::waitFor;

constexpr int64_t kPeerEpoch = 1797000000000001;
constexpr int kPeerMeasurements = 5;

using util::CollectingSink;

// Writes what robot 1 of a team of 2 says over 2.5 s, and what an adversary adds.
void writeTeamLog(const std::string& path, const TeamKey& key, const Authenticator& auth) {
  lcm_eventlog_t* log = lcm_eventlog_create(path.c_str(), "w");
  ASSERT_NE(log, nullptr);
  int64_t t = 1797000000000000;
  auto write = [&](const std::string& channel, const std::vector<uint8_t>& bytes) {
    lcm_eventlog_event_t e{};
    e.timestamp = t;
    e.channellen = static_cast<int32_t>(channel.size());
    e.datalen = static_cast<int32_t>(bytes.size());
    e.channel = const_cast<char*>(channel.c_str());
    e.data = const_cast<uint8_t*>(bytes.data());
    ASSERT_EQ(lcm_eventlog_write_event(log, &e), 0);
  };
  const util::Scene scene;
  unik::Rng rng(4);
  TeamLink peer(util::linkParams(1, 2, kPeerEpoch - 1), auth);
  std::string error;
  std::vector<uint8_t> first_heartbeat, a_measurement;
  for (int round = 0; round < 3; ++round) {
    for (int s = 0; s < 2 && round * 2 + s < kPeerMeasurements; ++s) {
      TeamMeasurement sent;
      ASSERT_TRUE(peer.offerOwn(scene.sense(1, static_cast<uint64_t>(round * 2 + s), rng), kPeerEpoch, t, &sent,
                                &error)) << error;
    }
    CollectingSink sink;
    peer.tick(t, sink);
    for (const auto& [channel, bytes] : sink.packets) {
      write(channel, bytes);
      if (channel.find("HEARTBEAT") != std::string::npos && first_heartbeat.empty()) first_heartbeat = bytes;
      if (channel.find("MEAS") != std::string::npos) a_measurement = bytes;
    }
    t += 1100000;  // [us] past the heartbeat period
  }
  write("UNIK_TEAM_MEAS", a_measurement);         // a duplicate
  write("UNIK_TEAM_HEARTBEAT", first_heartbeat);  // a replayed heartbeat
  const Authenticator forger(util::testKey(9), auth.mission(), util::testRoster(auth.mission()), util::testRobotKeys());  // the mission id is public
  TeamMeasurement fake{scene.sense(1, 9, rng), kPeerEpoch, t};
  std::vector<uint8_t> bytes;
  ASSERT_TRUE(encodeMeasurement(fake, "UNIK_TEAM_MEAS", &forger, &bytes, &error)) << error;
  write("UNIK_TEAM_MEAS", bytes);  // forged tag
  TeamMeasurement outsider{scene.sense(7, 0, rng), kPeerEpoch, t};
  ASSERT_TRUE(encodeMeasurement(outsider, "UNIK_TEAM_MEAS", &auth, &bytes, &error)) << error;
  write("UNIK_TEAM_MEAS", bytes);  // signed, but robot 7 is not in the team
  write("UNIK_TEAM_MEAS", std::vector<uint8_t>(50, 0xab));  // garbage
  // Issue 14, finding 7: a thief with a teammate's (robot 2's) stolen key and
  // the team key signs a measurement as robot 1: the tag verifies, robot 1's
  // receiver MAC for this robot (pairwise key k_01) does not.
  Roster forged = util::testRoster(auth.mission());
  forged.keys[1] = util::testRobotKey(2).publicKey();
  forged.keys[2] = util::testRobotKey(2, 99).publicKey();
  const Authenticator thief(key, auth.mission(), forged, {{1, util::testRobotKey(2)}});
  TeamMeasurement as_robot_1{scene.sense(1, 8, rng), kPeerEpoch, t};
  ASSERT_TRUE(encodeMeasurement(as_robot_1, "UNIK_TEAM_MEAS", &thief, &bytes, &error)) << error;
  write("UNIK_TEAM_MEAS", bytes);
  // The same team key in another mission: each of its packets is refused.
  const Authenticator other_mission(key, util::testMission(3), util::testRoster(util::testMission(3)), util::testRobotKeys());
  TeamMeasurement last_month{scene.sense(1, 0, rng), kPeerEpoch, t};
  ASSERT_TRUE(encodeMeasurement(last_month, "UNIK_TEAM_MEAS", &other_mission, &bytes, &error)) << error;
  write("UNIK_TEAM_MEAS", bytes);
  write("UNIK_TEAM_MEAS", bytes);
  lcm_eventlog_destroy(log);
}

// A child process that is killed (SIGKILL) and reaped on every way out of
// the test, its output in a file (not in the test runner's pipes).
class Child {
 public:
  Child(const std::string& exe, const std::vector<std::string>& args, const std::string& log) {
    std::vector<char*> argv{const_cast<char*>(exe.c_str())};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    posix_spawn_file_actions_t files;
    posix_spawn_file_actions_init(&files);
    posix_spawn_file_actions_addopen(&files, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&files, STDOUT_FILENO, STDERR_FILENO);
    if (posix_spawn(&pid_, exe.c_str(), &files, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&files);
  }
  ~Child() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  bool started() const { return pid_ > 0; }
  // Asks it to stop (SIGINT) and returns its wait status.
  int stop() {
    int status = -1;
    if (pid_ > 0 && kill(pid_, SIGINT) == 0 && waitpid(pid_, &status, 0) == pid_) pid_ = -1;
    return status;
  }

 private:
  pid_t pid_ = -1;
};

struct Status {
  int level = -1;
  std::string message;
  std::map<std::string, std::string> values;
  long number(const std::string& key) const {
    auto it = values.find(key);
    return it == values.end() ? -1 : std::stol(it->second);
  }
};

TEST(BridgeNode, SharesHandsOverAndReportsWithoutANetwork) {
  const fs::path dir = fs::temp_directory_path() / ("unik_bridge_node_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string key_path = (dir / "team.key").string();
  std::string error;
  ASSERT_TRUE(TeamKey::generate(key_path, &error)) << error;
  TeamKey key;
  ASSERT_TRUE(TeamKey::load(key_path, &key, &error)) << error;
  // The recording is dated (1797000000000000 us): a mission window around it.
  Mission mission = Mission::fresh(1797000000000000, 3600.0, util::testAuthorityKey().publicKey());
  const std::string mission_path = (dir / "mission").string();
  ASSERT_TRUE(Mission::generate(mission_path, mission, &error)) << error;
  const Authenticator auth(key, mission, util::testRoster(mission), util::testRobotKeys());
  const std::string log_path = (dir / "team.lcmlog").string();
  writeTeamLog(log_path, key, auth);

  ros::NodeHandle nh;
  const std::string name = "/bridge_under_test";
  nh.setParam(name + "/robot_id", 0);
  nh.setParam(name + "/team_size", 2);
  nh.setParam(name + "/grid/width", 10);
  nh.setParam(name + "/grid/height", 10);
  nh.setParam(name + "/team_key_file", key_path);
  nh.setParam(name + "/mission_file", mission_path);
  // Robot 0's own key and the mission's roster, tagged with the team key.
  const std::string robot_key_path = (dir / "robot_0.key").string();
  const auto seed = util::testRobotSeed(0);
  ASSERT_TRUE(writeNewPrivateFile(robot_key_path, toHex(seed.data(), seed.size()) + "\n", &error)) << error;
  const std::string roster_path = (dir / "roster").string();
  ASSERT_TRUE(Roster::generate(roster_path, util::testRoster(mission), key, mission, util::testAuthorityKey(), &error))
      << error;
  nh.setParam(name + "/robot_key_file", robot_key_path);
  nh.setParam(name + "/roster_file", roster_path);
  nh.setParam(name + "/bridge/boot_counter_file", (dir / "boot_counter").string());
  nh.setParam(name + "/lcm_url", "file://" + log_path + "?speed=1");
  nh.setParam(name + "/bridge/peer_stale_after", 1.5);
  nh.setParam(name + "/bridge/redeliver_period", 0.5);

  std::vector<unik_search::Measurement> handed;
  ros::Subscriber team_sub = nh.subscribe<unik_search::Measurement>(
      "/team_measurements", 100, [&](const unik_search::Measurement::ConstPtr& m) { handed.push_back(*m); });
  std::map<std::string, Status> statuses;
  std::set<int> peer_levels;
  ros::Subscriber diagnostics_sub = nh.subscribe<diagnostic_msgs::DiagnosticArray>(
      "/diagnostics", 100, [&](const diagnostic_msgs::DiagnosticArray::ConstPtr& m) {
        for (const auto& s : m->status) {
          Status status{static_cast<int>(s.level), s.message, {}};
          for (const auto& kv : s.values) status.values[kv.key] = kv.value;
          const std::string short_name = s.name.substr(s.name.find(": ") + 2);
          if (short_name == "lcm peer robot_1") peer_levels.insert(s.level);
          statuses[short_name] = status;
        }
      });
  ros::Publisher own_pub = nh.advertise<unik_search::Measurement>("/measurements", 10);
  ros::Publisher stream_pub = nh.advertise<unik_search::IntegratedMeasurement>("/integrated_measurements", 10);

  const std::string bridge_log = (dir / "bridge.log").string();
  Child bridge(std::string(UNIK_NODE_DIR) + "/lcm_bridge_node", {"__name:=bridge_under_test"}, bridge_log);
  ASSERT_TRUE(bridge.started());

  // Robot 1's five, with their epoch, then again and again: no estimator has
  // shown them integrated yet.
  std::set<uint64_t> sequences;
  auto seen = [&] {
    sequences.clear();
    for (const auto& m : handed) sequences.insert(m.sequence);
    return sequences.size() == kPeerMeasurements && handed.size() >= 2 * kPeerMeasurements;
  };
  ASSERT_TRUE(waitFor(seen, 20.0)) << handed.size() << " teammate measurements handed over";
  for (const auto& m : handed) {
    EXPECT_EQ(m.robot_id, 1);
    EXPECT_EQ(m.boot_epoch, static_cast<uint64_t>(kPeerEpoch));
    // With the packet robot 1 signed, for the estimator's durable log.
    RejectReason reason;
    EXPECT_TRUE(auth.verifyTeamPacket("UNIK_TEAM_MEAS", m.signed_packet.data(), m.signed_packet.size(), &reason))
        << "sequence " << m.sequence << ": " << toString(reason);
  }
  EXPECT_EQ(sequences, (std::set<uint64_t>{0, 1, 2, 3, 4}));

  // The estimator's stream shows them integrated: no more hand-overs.
  for (uint32_t i = 0; i < kPeerMeasurements; ++i) {
    unik_search::IntegratedMeasurement msg;
    msg.estimator_epoch = 42;
    msg.index = i;
    msg.measurement = *std::find_if(handed.begin(), handed.end(),
                                    [&](const unik_search::Measurement& m) { return m.sequence == i; });
    stream_pub.publish(msg);
  }
  ASSERT_TRUE(waitFor([&] { return statuses["lcm bridge"].number("awaiting integration") == 0; }, 10.0));
  const size_t settled = handed.size();

  // Own measurements: from `measurements`, and one only the estimator's stream shows.
  const util::Scene scene;
  unik::Rng rng(5);
  unik_search::Measurement own, stream_only, foreign;
  ASSERT_TRUE(unik::node::toMessage(scene.sense(0, 0, rng), scene.grid, &own));
  ASSERT_TRUE(unik::node::toMessage(scene.sense(0, 1, rng), scene.grid, &stream_only));
  ASSERT_TRUE(unik::node::toMessage(scene.sense(1, 77, rng), scene.grid, &foreign));
  ASSERT_TRUE(unik_test::waitForSubscribers(own_pub, 1, 10.0));
  own_pub.publish(own);
  own_pub.publish(own);      // a resend
  own_pub.publish(foreign);  // not this robot's: refused
  unik_search::IntegratedMeasurement msg;
  msg.estimator_epoch = 42;
  msg.index = kPeerMeasurements;
  msg.measurement = stream_only;
  stream_pub.publish(msg);
  ASSERT_TRUE(waitFor([&] { return statuses["lcm bridge"].number("own offered") == 2; }, 10.0))
      << statuses["lcm bridge"].number("own offered");
  EXPECT_EQ(statuses["lcm bridge"].number("own taken from the estimator's stream"), 1);

  // The log is over: robot 1 falls silent and goes STALE.
  ASSERT_TRUE(waitFor([&] { return peer_levels.count(diagnostic_msgs::DiagnosticStatus::OK) &&
                                   statuses["lcm peer robot_1"].level == diagnostic_msgs::DiagnosticStatus::STALE; },
                      20.0))
      << statuses["lcm peer robot_1"].message;
  EXPECT_NE(statuses["lcm peer robot_1"].message.find("silent"), std::string::npos);
  EXPECT_EQ(handed.size(), settled) << "handed over again after the estimator had them";

  const Status& peer = statuses["lcm peer robot_1"];
  EXPECT_EQ(peer.number("received"), kPeerMeasurements);
  EXPECT_GE(peer.number("duplicates"), 1);
  EXPECT_EQ(peer.number("heartbeats"), 3);
  EXPECT_EQ(peer.number("rejected replayed"), 1);
  EXPECT_EQ(peer.number("gaps"), 0);
  EXPECT_NE(peer.values.at("last heard [s ago]"), "never");
  const Status& link = statuses["lcm bridge"];
  EXPECT_EQ(link.values.at("LCM").rfind(std::to_string(LCM_VERSION_MAJOR) + "." + std::to_string(LCM_VERSION_MINOR), 0),
            0u)
      << link.values.at("LCM");
  EXPECT_NE(link.values.at("LCM").find("liblcm"), std::string::npos) << "the library file loaded";
  EXPECT_EQ(link.number("rejected unauthenticated bad_mac"), 1);
  EXPECT_EQ(link.number("rejected unauthenticated bad_receiver_mac"), 1);
  EXPECT_GE(link.number("senders checked by receiver MAC"), kPeerMeasurements);
  EXPECT_EQ(link.number("senders checked by signature"), 0);
  EXPECT_EQ(link.number("rejected unauthenticated too_short"), 1);
  EXPECT_EQ(link.number("rejected unauthenticated wrong_mission"), 2);
  EXPECT_EQ(link.number("rejected outside the team unknown_robot"), 1);
  EXPECT_EQ(link.number("handed to the estimator"), kPeerMeasurements);
  EXPECT_GE(link.number("handed over again"), kPeerMeasurements);
  // A file:// URL in read mode refuses every publish: counted and a warning.
  EXPECT_GT(link.number("publish failures"), 0);
  EXPECT_EQ(link.level, diagnostic_msgs::DiagnosticStatus::WARN) << link.message;

  const int status = bridge.stop();
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "status " << status;
  if (!HasFailure()) fs::remove_all(dir);  // else keep bridge.log
}

}  // namespace
