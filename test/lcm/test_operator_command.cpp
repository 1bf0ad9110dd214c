// Operator commands: the command line's words, content checks, and the team
// link's handling on the operator channel: every refusal counted under its
// reason with nothing handed on, each command applied once and in order,
// and re-sent to a teammate whose heartbeat shows it missed one.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include <lcm/eventlog.h>
#include <unik_lcm/operator_command_t.hpp>

#include "lcm_test_util.hpp"
#include "unik_search/core/operator_observation.hpp"
#include "unik_search/lcm/operator_command.hpp"

namespace unik::team {
namespace {

using Kind = OperatorCommand::Kind;

using testing::CollectingSink;
using testing::run;

OperatorCommand parse(const std::vector<std::string>& words) {
  OperatorCommand c;
  std::string error;
  EXPECT_TRUE(parseOperatorWords(words, &c, &error)) << error;
  return c;
}

std::string parseError(const std::vector<std::string>& words) {
  OperatorCommand c;
  std::string error;
  EXPECT_FALSE(parseOperatorWords(words, &c, &error));
  return error;
}

TEST(OperatorWords, ParsesEveryCommand) {
  EXPECT_EQ(parse({"pause", "1"}).robot_id, 1);
  EXPECT_EQ(parse({"pause", "all"}).robot_id, OperatorCommand::kAllRobots);
  EXPECT_EQ(parse({"resume", "0"}).kind, Kind::kResume);
  EXPECT_EQ(parse({"abort", "all"}).kind, Kind::kAbort);
  const OperatorCommand add = parse({"no-go", "add", "3,4", "17"});
  EXPECT_EQ(add.kind, Kind::kNoGoAdd);
  EXPECT_EQ(add.cells, (std::vector<int>{3, 4, 17}));
  EXPECT_TRUE(parse({"no-go", "clear"}).cells.empty());
  EXPECT_EQ(parse({"no-go", "clear", "4"}).cells, std::vector<int>{4});
  EXPECT_EQ(parse({"confirm", "12"}).kind, Kind::kConfirm);
  EXPECT_EQ(parse({"reject", "12"}).cells, std::vector<int>{12});
}

TEST(OperatorWords, NamesWhatIsWrong) {
  EXPECT_NE(parseError({}).find("no command"), std::string::npos);
  EXPECT_NE(parseError({"halt", "1"}).find("unknown command 'halt'"), std::string::npos);
  EXPECT_NE(parseError({"pause"}).find("one ROBOT"), std::string::npos);
  EXPECT_NE(parseError({"pause", "-1"}).find("robot '-1'"), std::string::npos);
  EXPECT_NE(parseError({"pause", "1", "2"}).find("one ROBOT"), std::string::npos);
  EXPECT_NE(parseError({"no-go", "add"}).find("at least one cell"), std::string::npos);
  EXPECT_NE(parseError({"no-go", "drop", "3"}).find("'add CELLS' or 'clear"), std::string::npos);
  EXPECT_NE(parseError({"no-go", "add", "3,x"}).find("cell 'x'"), std::string::npos);
  EXPECT_NE(parseError({"confirm", "3", "4"}).find("exactly one CELL"), std::string::npos);
  EXPECT_NE(parseError({"reject"}).find("exactly one CELL"), std::string::npos);
}

class OperatorLinkTest : public ::testing::Test {
 protected:
  static constexpr int64_t kNow = 1000000000;  // [us] the receiver's clock in these tests

  OperatorCommand command(Kind kind, int64_t sequence, std::vector<int> cells = {}, int robot = -1) {
    OperatorCommand c;
    c.kind = kind;
    c.sender_id = 0;
    c.sequence = sequence;
    c.sender_utime = kNow - 1000;
    c.robot_id = robot;
    c.confidence = kind == Kind::kConfirm || kind == Kind::kReject ? 0.99 : 0.0;
    c.cells = std::move(cells);
    return c;
  }
  std::vector<uint8_t> sign(const OperatorCommand& c, const Authenticator& with) {
    std::vector<uint8_t> bytes;
    std::string error;
    EXPECT_TRUE(encodeOperatorCommand(c, "UNIK_TEAM_OPERATOR", with, &bytes, &error)) << error;
    return bytes;
  }
  void receive(const std::vector<uint8_t>& bytes, int64_t now = kNow) {
    link.onPacket("UNIK_TEAM_OPERATOR", bytes.data(), bytes.size(), now);
  }
  uint64_t rejected(const std::string& reason) {
    const LinkStats s = link.stats();
    auto it = s.operator_rejected.find(reason);
    return it == s.operator_rejected.end() ? 0 : it->second;
  }
  size_t popAll() {
    size_t n = 0;
    OperatorCommand out;
    while (link.popOperatorCommand(&out)) ++n;
    return n;
  }

  Authenticator auth{testing::testKey(), testing::testMission(), testing::testRoster(), testing::testRobotKeys()};
  TeamLink link{testing::linkParams(0, 3), auth};  // a 10x10 grid, 3 robots
};

TEST_F(OperatorLinkTest, AcceptsAVerifiedCommandOnceAndReportsItsSequence) {
  const auto bytes = sign(command(Kind::kNoGoAdd, 5, {7, 8}), auth);
  EXPECT_EQ(bytes.size(), 88u + 4u * 2u);
  EXPECT_EQ(bytes.size(), minPacketSize(PacketKind::kOperatorCommand) + 8u);
  receive(bytes);
  receive(bytes);  // a re-send: a duplicate, not a rejection
  OperatorCommand out;
  ASSERT_TRUE(link.popOperatorCommand(&out));
  EXPECT_EQ(out.kind, Kind::kNoGoAdd);
  EXPECT_EQ(out.cells, (std::vector<int>{7, 8}));
  EXPECT_EQ(out.sequence, 5);
  EXPECT_FALSE(link.popOperatorCommand(&out));
  const LinkStats s = link.stats();
  EXPECT_EQ(s.operator_accepted, 1u);
  EXPECT_EQ(s.operator_duplicates, 1u);
  EXPECT_TRUE(s.operator_rejected.empty());
  EXPECT_EQ(s.operator_sequence, 5);
  // The robot's heartbeats say so.
  CollectingSink sink;
  link.tick(kNow, sink);
  TeamLink peer(testing::linkParams(1, 3), auth);
  for (const auto& [channel, packet] : sink.packets) peer.onPacket(channel, packet.data(), packet.size(), kNow);
  EXPECT_EQ(peer.stats().peers.at(0).status.operator_sequence, 5);
}

// Every refusal: counted under its name, nothing handed on, nothing changed.
TEST_F(OperatorLinkTest, RefusesBadCommandsWithANamedReason) {
  const Authenticator other_key(testing::testKey(9), testing::testMission());
  const Authenticator other_mission(testing::testKey(), testing::testMission(5));
  receive(sign(command(Kind::kPause, 1, {}, 1), other_key));
  EXPECT_EQ(rejected("bad_mac"), 1u);
  auto tampered = sign(command(Kind::kPause, 1, {}, 1), auth);
  tampered[45] ^= 1;  // robot_id's low byte (offset 44-45): robot 1 -> 0
  receive(tampered);
  EXPECT_EQ(rejected("bad_mac"), 2u);
  receive(sign(command(Kind::kPause, 1, {}, 1), other_mission));
  EXPECT_EQ(rejected("wrong_mission"), 1u);
  receive(sign(command(Kind::kPause, 1, {}, 3), auth));  // robots 0..2
  EXPECT_EQ(rejected("unknown_robot"), 1u);
  receive(sign(command(Kind::kNoGoAdd, 1, {5}, 1), auth));  // a cell command for one robot
  EXPECT_EQ(rejected("unknown_robot"), 2u);
  receive(sign(command(Kind::kNoGoAdd, 1, {5, 100}), auth));  // 10x10: cells 0..99
  EXPECT_EQ(rejected("cell_off_grid"), 1u);
  EXPECT_EQ(link.stats().operator_last_rejected, "cell_off_grid: cell 100 is off the 10x10 grid");
  receive(sign(command(Kind::kConfirm, 1, {5, 6}), auth));
  EXPECT_EQ(rejected("bad_cells"), 1u);
  receive(sign(command(Kind::kNoGoAdd, 1, {5, 5}), auth));
  EXPECT_EQ(rejected("bad_cells"), 2u);
  receive(sign(command(Kind::kPause, 1, {5}), auth));
  EXPECT_EQ(rejected("bad_cells"), 3u);
  OperatorCommand unsure = command(Kind::kReject, 1, {5});
  unsure.confidence = 0.5;
  receive(sign(unsure, auth));
  EXPECT_EQ(rejected("bad_confidence"), 1u);
  receive(sign(command(Kind::kPause, 0), auth));
  EXPECT_EQ(rejected("bad_sequence"), 1u);
  OperatorCommand old = command(Kind::kPause, 1);
  old.sender_utime = kNow - 61 * 1000000;  // operator_max_age_s = 60
  receive(sign(old, auth));
  OperatorCommand ahead = command(Kind::kPause, 1);
  ahead.sender_utime = kNow + 6 * 1000000;  // operator_max_skew_s = 5
  receive(sign(ahead, auth));
  EXPECT_EQ(rejected("stale_command"), 2u);
  unik_lcm::operator_command_t unknown{};
  unknown.version = unik_lcm::operator_command_t::VERSION;
  unknown.sequence = 1;
  unknown.sender_utime = kNow;
  unknown.command = 9;
  receive(testing::taggedPacket(unknown, "UNIK_TEAM_OPERATOR", auth));
  EXPECT_EQ(rejected("unknown_command"), 1u);
  const auto good = sign(command(Kind::kPause, 1, {}, 1), auth);
  receive(std::vector<uint8_t>(good.begin(), good.end() - 1));
  EXPECT_EQ(rejected("bad_length") + rejected("too_short"), 1u);
  EXPECT_EQ(popAll(), 0u) << "nothing refused may reach the robot";
  EXPECT_EQ(link.stats().operator_sequence, 0);
  // The genuine command still goes through afterwards.
  receive(good);
  EXPECT_EQ(popAll(), 1u);
}

// Sequences increase per sender: an older command (a replay, or one that
// would undo a newer one) is refused; another sender has its own sequence.
TEST_F(OperatorLinkTest, RefusesReplaysAndOutOfOrderCommands) {
  const auto pause = sign(command(Kind::kPause, 3, {}, 1), auth);
  const auto resume = sign(command(Kind::kResume, 4, {}, 1), auth);
  receive(resume);
  receive(pause);
  EXPECT_EQ(rejected("replayed"), 1u);
  EXPECT_EQ(link.stats().operator_duplicates, 0u);
  OperatorCommand other = command(Kind::kPause, 1, {}, 1);
  other.sender_id = 7;
  receive(sign(other, auth));
  OperatorCommand out;
  ASSERT_TRUE(link.popOperatorCommand(&out));
  EXPECT_EQ(out.kind, Kind::kResume);
  ASSERT_TRUE(link.popOperatorCommand(&out));
  EXPECT_EQ(out.sender_id, 7);
  EXPECT_FALSE(link.popOperatorCommand(&out));
  EXPECT_EQ(link.stats().operator_sequence, 4);
}

// A robot that missed commands gets them again, in order, from a teammate
// that heard its heartbeat (operator_sequence older than what it holds);
// bounded per heartbeat and suppressed for a while once sent.
TEST_F(OperatorLinkTest, ResendsCommandsATeammateMissed) {
  TeamLinkParams params = testing::linkParams(0, 3);
  params.operator_resend_per_heartbeat = 2;
  TeamLink holder(params, auth);
  TeamLink late(testing::linkParams(1, 3), auth);
  for (int64_t seq : {1, 2, 3}) {
    const auto bytes = sign(command(Kind::kNoGoAdd, seq, {static_cast<int>(seq)}), auth);
    holder.onPacket("UNIK_TEAM_OPERATOR", bytes.data(), bytes.size(), kNow);
  }
  EXPECT_EQ(holder.stats().operator_accepted, 3u);
  auto exchange = [&](int64_t now) {
    CollectingSink from_late, from_link;
    late.tick(now, from_late);
    for (const auto& [ch, b] : from_late.packets) holder.onPacket(ch, b.data(), b.size(), now);
    holder.tick(now, from_link);
    size_t resent = 0;
    for (const auto& [ch, b] : from_link.packets) {
      resent += ch == "UNIK_TEAM_OPERATOR";
      late.onPacket(ch, b.data(), b.size(), now);
    }
    return resent;
  };
  EXPECT_EQ(exchange(kNow), 2u);  // at most 2 per heartbeat: sequences 1 and 2
  OperatorCommand out;
  ASSERT_TRUE(late.popOperatorCommand(&out));
  EXPECT_EQ(out.sequence, 1);
  ASSERT_TRUE(late.popOperatorCommand(&out));
  EXPECT_EQ(out.sequence, 2);
  EXPECT_EQ(exchange(kNow + 1000000), 1u);  // then 3
  ASSERT_TRUE(late.popOperatorCommand(&out));
  EXPECT_EQ(out.sequence, 3);
  EXPECT_EQ(late.stats().operator_sequence, 3);
  EXPECT_EQ(exchange(kNow + 2000000), 0u);  // up to date: nothing more
  EXPECT_EQ(holder.stats().operator_resent, 3u);
  EXPECT_TRUE(late.stats().operator_rejected.empty());
}

// Commands past operator_max_age are not re-sent (the teammate would refuse them).
TEST_F(OperatorLinkTest, DoesNotResendStaleCommands) {
  TeamLink late(testing::linkParams(1, 3), auth);
  receive(sign(command(Kind::kPause, 1, {}, 1), auth));
  const int64_t later = kNow + 61 * 1000000;
  CollectingSink from_late, from_link;
  late.tick(later, from_late);
  for (const auto& [ch, b] : from_late.packets) link.onPacket(ch, b.data(), b.size(), later);
  link.tick(later, from_link);
  for (const auto& [ch, b] : from_link.packets) EXPECT_NE(ch, "UNIK_TEAM_OPERATOR");
}

// Operator observations never travel as measurements.
TEST_F(OperatorLinkTest, OperatorObservationsAreNotShared) {
  const Measurement obs = operatorObservation(1, 4, 12, false, 0.99);
  const auto bytes = testing::signedMeasurement(TeamMeasurement{obs, 1, kNow}, auth);
  link.onPacket("UNIK_TEAM_MEAS", bytes.data(), bytes.size(), kNow);
  TeamMeasurement got;
  EXPECT_FALSE(link.popPeerMeasurement(&got));
  EXPECT_EQ(link.stats().peers.at(1).rejected.at("operator_observation_relayed"), 1u);
  std::string error;
  EXPECT_FALSE(link.offerOwn(operatorObservation(0, 4, 12, false, 0.99), kNow, nullptr, &error));
  EXPECT_NE(error.find("never shared"), std::string::npos) << error;
}

// unik_operator as a process: its LCM URL is a file:// log in write mode
// (LCM's log provider records what is published), fed to a team link
// afterwards. Bad arguments: exit 2, usage, nothing sent (no log written).
TEST(UnikOperatorCli, SendsOneSignedCommandOrNothing) {
  char name[] = "/tmp/unik_operator_XXXXXX";
  const std::string dir = mkdtemp(name);
  std::string error;
  ASSERT_TRUE(TeamKey::generate(dir + "/team.key", &error)) << error;
  const Mission mission = Mission::fresh(nowMicros(), 3600.0);
  ASSERT_TRUE(Mission::generate(dir + "/mission", mission, &error)) << error;
  const std::string base = std::string(UNIK_OPERATOR_EXE) + " --key " + dir + "/team.key --sequence-file " + dir +
                           "/sequence --team 3 --grid 10x10 --lcm-url 'file://" + dir + "/";
  int status = 0;
  std::string output = run(base + "sent.lcmlog?mode=w' no-go add 3,4", &status);
  ASSERT_EQ(status, 0) << output;
  EXPECT_NE(output.find("sent no-go add 3 4 (sender 0, sequence 1"), std::string::npos) << output;
  output = run(base + "sent2.lcmlog?mode=w' --confidence 0.9 reject 17", &status);
  ASSERT_EQ(status, 0) << output;
  EXPECT_NE(output.find("sequence 2"), std::string::npos) << output;
  for (const char* bad : {"pause 3", "pause", "no-go add 100", "halt 1", "reject 1,2", "--confidence 1.5 reject 1",
                          "--repeat 0 pause 1", "--sender -1 pause 1"}) {
    output = run(base + "bad.lcmlog?mode=w' " + bad, &status);
    EXPECT_EQ(status, 2) << bad << ": " << output;
    EXPECT_NE(output.find("usage: unik_operator"), std::string::npos) << bad;
    EXPECT_FALSE(std::filesystem::exists(dir + "/bad.lcmlog")) << bad << ": something was sent";
  }
  // What the robots receive: three copies of each, one applied.
  TeamKey key;
  ASSERT_TRUE(TeamKey::load(dir + "/team.key", &key, &error)) << error;
  const Authenticator robot_auth(key, mission, testing::testRoster(mission), testing::testRobotKeys());
  TeamLink robot(testing::linkParams(2, 3), robot_auth);
  int events = 0;
  for (const char* log_name : {"/sent.lcmlog", "/sent2.lcmlog"}) {
    lcm_eventlog_t* log = lcm_eventlog_create((dir + log_name).c_str(), "r");
    ASSERT_NE(log, nullptr);
    while (lcm_eventlog_event_t* event = lcm_eventlog_read_next_event(log)) {
      EXPECT_EQ(std::string(event->channel), "UNIK_TEAM_OPERATOR");
      robot.onPacket(event->channel, static_cast<const uint8_t*>(event->data), event->datalen, nowMicros());
      lcm_eventlog_free_event(event);
      ++events;
    }
    lcm_eventlog_destroy(log);
  }
  EXPECT_EQ(events, 6);
  const LinkStats s = robot.stats();
  EXPECT_EQ(s.operator_accepted, 2u);
  EXPECT_EQ(s.operator_duplicates, 4u);
  EXPECT_TRUE(s.operator_rejected.empty()) << countsJson(s.operator_rejected);
  OperatorCommand got;
  ASSERT_TRUE(robot.popOperatorCommand(&got));
  EXPECT_EQ(got.kind, Kind::kNoGoAdd);
  EXPECT_EQ(got.cells, (std::vector<int>{3, 4}));
  ASSERT_TRUE(robot.popOperatorCommand(&got));
  EXPECT_EQ(got.kind, Kind::kReject);
  EXPECT_EQ(got.cells, std::vector<int>{17});
  EXPECT_DOUBLE_EQ(got.confidence, 0.9);
  EXPECT_EQ(got.sequence, 2);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace unik::team
