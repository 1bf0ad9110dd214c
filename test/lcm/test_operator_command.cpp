// Operator commands: the command line's words, content checks, and the team
// link's handling on the operator channel: every refusal counted under its
// reason with nothing handed on, each command applied once and in order,
// and re-sent to a teammate whose heartbeat shows it missed one; only an
// operator key of the roster makes one (issue 19: forged, renamed,
// replayed and out-of-window commands, revoked operators, two operators,
// a robot clock behind).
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
    c.sender_id = 1;
    c.sequence = sequence;
    c.sender_utime = kNow - 1000;
    c.robot_id = robot;
    c.confidence = kind == Kind::kConfirm || kind == Kind::kReject ? 0.99 : 0.0;
    c.cells = std::move(cells);
    return c;
  }
  // Tagged with `with`'s mission key, signed by the roster key of operator
  // c.sender_id (or by `signer`).
  std::vector<uint8_t> sign(const OperatorCommand& c, const Authenticator& with, const RobotKey* signer = nullptr) {
    std::vector<uint8_t> bytes;
    std::string error;
    const RobotKey own = testing::testOperatorKey(c.sender_id);
    EXPECT_TRUE(encodeOperatorCommand(c, "UNIK_TEAM_OPERATOR", with, signer ? *signer : own, &bytes, &error)) << error;
    return bytes;
  }
  // The mission's roster with operators 1 and 2.
  static Roster twoOperators() {
    Roster roster = testing::testRoster();
    roster.operators[2] = testing::testOperatorKey(2).publicKey();
    return roster;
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

  Authenticator auth{testing::testKey(), testing::testMission(), twoOperators(), testing::testRobotKeys()};
  TeamLink link{testing::linkParams(0, 3), auth};  // a 10x10 grid, 3 robots
};

TEST_F(OperatorLinkTest, AcceptsAVerifiedCommandOnceAndReportsItsSequence) {
  const auto bytes = sign(command(Kind::kNoGoAdd, 5, {7, 8}), auth);
  EXPECT_EQ(bytes.size(), 152u + 4u * 2u);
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
  EXPECT_EQ(rejected("stale_command"), 1u);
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
  other.sender_id = 2;
  receive(sign(other, auth));
  OperatorCommand out;
  ASSERT_TRUE(link.popOperatorCommand(&out));
  EXPECT_EQ(out.kind, Kind::kResume);
  ASSERT_TRUE(link.popOperatorCommand(&out));
  EXPECT_EQ(out.sender_id, 2);
  EXPECT_FALSE(link.popOperatorCommand(&out));
  EXPECT_EQ(link.stats().operator_sequence, 4 + 1);  // the sum over operators
  EXPECT_EQ(link.stats().operator_sequences, (std::map<int, int64_t>{{1, 4}, {2, 1}}));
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

// Issue 19, finding 1: before, a command carried only the mission-key MAC,
// so every robot and the ground station could make one under any operator
// id and sequence. Now the roster's operator key signs it: a robot key, the
// observer key, a key outside the roster or no signature (the team key
// alone) is refused, and a forgery at sequence 2^40 - 1 locks nobody out.
TEST_F(OperatorLinkTest, RefusesCommandsForgedWithoutTheOperatorKey) {
  const RobotKey robot_key = testing::testRobotKey(2);
  const RobotKey observer_key = testing::testObserverKey();
  const RobotKey outsider = testing::testOperatorKey(9);  // an operator key no roster lists
  OperatorCommand forged = command(Kind::kReject, 1, {12});
  receive(sign(forged, auth, &robot_key));
  receive(sign(forged, auth, &observer_key));
  receive(sign(forged, auth, &outsider));
  // The team key alone: a correct tag, no signature at all.
  auto unsigned_bytes = sign(forged, auth);
  std::fill(unsigned_bytes.end() - static_cast<long>(kTagBytes + kSignatureBytes),
            unsigned_bytes.end() - static_cast<long>(kTagBytes), 0);
  auth.sign("UNIK_TEAM_OPERATOR", unsigned_bytes.data(), unsigned_bytes.size());
  receive(unsigned_bytes);
  OperatorCommand abort_all = command(Kind::kAbort, 2);
  receive(sign(abort_all, auth, &robot_key));
  EXPECT_EQ(rejected("bad_signature"), 5u);
  // At 2^40 - 1 (before, it made every later command `replayed`): refused
  // by the window before its signature is even checked.
  receive(sign(command(Kind::kAbort, kMaxOperatorSequence), auth, &robot_key));
  EXPECT_EQ(rejected("out_of_window"), 1u);
  OperatorCommand unlisted = command(Kind::kAbort, 1);
  unlisted.sender_id = 5;  // no operator 5 in the roster
  receive(sign(unlisted, auth, &outsider));
  EXPECT_EQ(rejected("not_in_roster"), 1u);
  EXPECT_EQ(popAll(), 0u);
  EXPECT_EQ(link.stats().operator_sequence, 0) << "a forgery moved the sequence";
  // The real operator's first command still goes through.
  receive(sign(command(Kind::kPause, 1, {}, 1), auth));
  OperatorCommand out;
  ASSERT_TRUE(link.popOperatorCommand(&out));
  EXPECT_EQ(out.kind, Kind::kPause);
  EXPECT_EQ(link.stats().operator_accepted, 1u);
}

// An insider relaying a genuine command cannot rename it (another operator
// number) nor alter it (another cell), even re-tagging it with the team
// key; relayed as it came, it is accepted by a robot that lacked it.
TEST_F(OperatorLinkTest, RefusesRelayedCommandsRenamedOrAlteredByAnInsider) {
  const auto genuine = sign(command(Kind::kConfirm, 1, {12}), auth);
  auto renamed = genuine;
  renamed[kRobotIdOffset + 1] = 2;  // sender_id 1 -> operator 2 (listed)
  auth.sign("UNIK_TEAM_OPERATOR", renamed.data(), renamed.size());
  auto altered = genuine;
  const size_t cell = genuine.size() - kTagBytes - kSignatureBytes - 4;
  altered[cell + 3] = 13;  // cell 12 -> 13
  auth.sign("UNIK_TEAM_OPERATOR", altered.data(), altered.size());
  auto kind_changed = genuine;
  kind_changed[kRobotIdOffset + 2 + 8 + 8] = static_cast<uint8_t>(Kind::kReject);
  auth.sign("UNIK_TEAM_OPERATOR", kind_changed.data(), kind_changed.size());
  receive(renamed);
  receive(altered);
  receive(kind_changed);
  EXPECT_EQ(rejected("bad_signature"), 3u);
  EXPECT_EQ(popAll(), 0u);
  receive(genuine);
  OperatorCommand out;
  ASSERT_TRUE(link.popOperatorCommand(&out));
  EXPECT_EQ(out.kind, Kind::kConfirm);
  EXPECT_EQ(out.cells, std::vector<int>{12});
  EXPECT_EQ(out.sender_id, 1);
}

// Replays: the same bytes again are a duplicate (applied once); an older
// command no longer held (operator_store_capacity 1) after a newer one is
// refused; a recording replayed to a robot that never heard it, minutes
// later, is stale by the robot's clock.
TEST_F(OperatorLinkTest, RefusesReplayedCommands) {
  TeamLinkParams params = testing::linkParams(0, 3);
  params.operator_store_capacity = 1;
  TeamLink robot(params, auth);
  const auto pause = sign(command(Kind::kPause, 1, {}, 1), auth);
  const auto resume = sign(command(Kind::kResume, 2, {}, 1), auth);
  for (const auto* bytes : {&pause, &pause, &resume, &pause, &resume}) {
    robot.onPacket("UNIK_TEAM_OPERATOR", bytes->data(), bytes->size(), kNow);
  }
  const LinkStats s = robot.stats();
  EXPECT_EQ(s.operator_accepted, 2u);
  EXPECT_EQ(s.operator_duplicates, 2u);
  EXPECT_EQ(s.operator_rejected.at("replayed"), 1u);  // the pause after the resume: it would undo it
  OperatorCommand out;
  ASSERT_TRUE(robot.popOperatorCommand(&out));
  EXPECT_EQ(out.kind, Kind::kPause);
  ASSERT_TRUE(robot.popOperatorCommand(&out));
  EXPECT_EQ(out.kind, Kind::kResume);
  EXPECT_FALSE(robot.popOperatorCommand(&out));
  TeamLink fresh(testing::linkParams(1, 3), auth);
  const int64_t later = kNow + 10 * 60 * 1000000LL;
  fresh.onPacket("UNIK_TEAM_OPERATOR", pause.data(), pause.size(), later);
  EXPECT_FALSE(fresh.popOperatorCommand(&out));
  EXPECT_EQ(fresh.stats().operator_rejected.at("stale_command"), 1u);
}

// A sequence more than operator_sequence_window past the last accepted one
// is refused, not adopted: the operator's next command still goes through
// (before, a forged 2^40 - 1 made every later command `replayed`).
TEST_F(OperatorLinkTest, RefusesASequenceJumpBeyondTheWindow) {
  const int64_t window = testing::linkParams(0, 3).operator_sequence_window;
  ASSERT_EQ(window, 1024);
  receive(sign(command(Kind::kPause, 1 + window + 1, {}, 1), auth));  // first: past [1, window]
  receive(sign(command(Kind::kPause, kMaxOperatorSequence, {}, 1), auth));
  EXPECT_EQ(rejected("out_of_window"), 2u);
  receive(sign(command(Kind::kPause, 1, {}, 1), auth));
  receive(sign(command(Kind::kResume, 1 + window, {}, 1), auth));  // exactly window past: accepted
  receive(sign(command(Kind::kPause, 1 + 2 * window + 1, {}, 1), auth));
  EXPECT_EQ(rejected("out_of_window"), 3u);
  EXPECT_NE(link.stats().operator_last_rejected.find("refused, not adopted"), std::string::npos)
      << link.stats().operator_last_rejected;
  receive(sign(command(Kind::kAbort, 2 + window, {}, 1), auth));
  OperatorCommand out;
  std::vector<int64_t> accepted;
  while (link.popOperatorCommand(&out)) accepted.push_back(out.sequence);
  EXPECT_EQ(accepted, (std::vector<int64_t>{1, 1 + window, 2 + window}));
}

// An operator revoked by a roster update (a higher version without it) is
// refused from then on, and its held commands are no longer re-sent; the
// other operator goes on. Updates not newer, of another mission or
// changing robots are refused.
TEST_F(OperatorLinkTest, RefusesARevokedOperatorAfterTheRosterUpdate) {
  OperatorCommand by_two = command(Kind::kNoGoAdd, 1, {4});
  by_two.sender_id = 2;
  receive(sign(by_two, auth));
  EXPECT_EQ(popAll(), 1u);
  EXPECT_EQ(link.stats().roster_version, 1);
  Roster update = twoOperators();
  update.version = 2;
  update.operators.erase(2);
  std::string error;
  ASSERT_TRUE(link.adoptRoster(update, &error)) << error;
  EXPECT_EQ(link.stats().roster_version, 2);
  EXPECT_EQ(link.stats().roster_updates, 1u);
  by_two.sequence = 2;
  receive(sign(by_two, auth));
  EXPECT_EQ(rejected("not_in_roster"), 1u);
  EXPECT_NE(link.stats().operator_last_rejected.find("revoked by roster version 2"), std::string::npos)
      << link.stats().operator_last_rejected;
  receive(sign(command(Kind::kPause, 1, {}, 1), auth));
  EXPECT_EQ(popAll(), 1u);
  EXPECT_EQ(link.stats().operator_sequences, (std::map<int, int64_t>{{1, 1}}));
  // A teammate that missed everything gets operator 1's command only.
  TeamLink late(testing::linkParams(1, 3), auth);
  CollectingSink from_late, from_link;
  late.tick(kNow, from_late);
  for (const auto& [ch, b] : from_late.packets) link.onPacket(ch, b.data(), b.size(), kNow);
  link.tick(kNow, from_link);
  size_t resent = 0;
  for (const auto& [ch, b] : from_link.packets) resent += ch == "UNIK_TEAM_OPERATOR";
  EXPECT_EQ(resent, 1u);
  Roster same = update;
  EXPECT_FALSE(link.adoptRoster(same, &error));
  EXPECT_NE(error.find("not newer"), std::string::npos) << error;
  Roster robots_changed = update;
  robots_changed.version = 3;
  robots_changed.keys.erase(2);
  EXPECT_FALSE(link.adoptRoster(robots_changed, &error));
  EXPECT_NE(error.find("robots or observers"), std::string::npos) << error;
  Roster other_mission = update;
  other_mission.version = 3;
  other_mission.mission_id = testing::testMission(5).id;
  EXPECT_FALSE(link.adoptRoster(other_mission, &error));
  EXPECT_EQ(link.stats().roster_version, 2);
}

// Two operators sending at once: sequences are per operator, so their
// commands interleave and every one is applied, in arrival order; a
// teammate that missed them all gets all five again.
TEST_F(OperatorLinkTest, AcceptsTwoOperatorsInterleaving) {
  std::vector<std::pair<int, int64_t>> sent = {{1, 1}, {2, 1}, {2, 2}, {1, 2}, {1, 3}};
  for (const auto& [op, seq] : sent) {
    OperatorCommand c = command(Kind::kNoGoAdd, seq, {10 * op + static_cast<int>(seq)});
    c.sender_id = op;
    receive(sign(c, auth));
  }
  OperatorCommand out;
  std::vector<std::pair<int, int64_t>> applied;
  while (link.popOperatorCommand(&out)) applied.emplace_back(out.sender_id, out.sequence);
  EXPECT_EQ(applied, sent);
  EXPECT_TRUE(link.stats().operator_rejected.empty()) << countsJson(link.stats().operator_rejected);
  EXPECT_EQ(link.stats().operator_sequence, 3 + 2);
  TeamLink late(testing::linkParams(1, 3), auth);
  for (int64_t t = kNow; late.stats().operator_accepted < sent.size() && t < kNow + 10 * 1000000; t += 1000000) {
    CollectingSink from_late, from_link;
    late.tick(t, from_late);
    for (const auto& [ch, b] : from_late.packets) link.onPacket(ch, b.data(), b.size(), t);
    link.tick(t, from_link);
    for (const auto& [ch, b] : from_link.packets) late.onPacket(ch, b.data(), b.size(), t);
  }
  EXPECT_EQ(late.stats().operator_accepted, sent.size());
  EXPECT_EQ(late.stats().operator_sequences, (std::map<int, int64_t>{{1, 3}, {2, 2}}));
  EXPECT_TRUE(late.stats().operator_rejected.empty()) << countsJson(late.stats().operator_rejected);
}

// Finding 6: a robot whose clock is 10 s behind the operator's accepted no
// command (each looked 10 s ahead, past operator_max_skew 5 s). Freshness
// is now the robot's receive time corrected by the lag it observed: fresh
// commands are accepted, and the robot says its clock is behind.
TEST_F(OperatorLinkTest, AcceptsFreshCommandsOnARobotWhoseClockIsBehind) {
  constexpr int64_t kBehind = 10 * 1000000;  // [us]
  for (int64_t seq = 1; seq <= 3; ++seq) {
    OperatorCommand c = command(Kind::kNoGoAdd, seq, {static_cast<int>(seq)});
    c.sender_utime = kNow + seq * 1000000;             // the operator's clock
    receive(sign(c, auth), c.sender_utime - kBehind + 2000);  // 2 ms on the way, by a clock 10 s behind
  }
  EXPECT_EQ(popAll(), 3u);
  EXPECT_TRUE(link.stats().operator_rejected.empty()) << countsJson(link.stats().operator_rejected);
  EXPECT_NEAR(link.stats().clock_behind_operator_s, 10.0, 0.01);
  CollectingSink sink;
  link.tick(kNow, sink);
  EXPECT_NE(link.stats().clock_warning.find("10.0 s behind the operator's"), std::string::npos)
      << link.stats().clock_warning;
  // Still stale when really old: 61 s after it was sent, by the corrected clock.
  OperatorCommand old = command(Kind::kPause, 4, {}, 1);
  old.sender_utime = kNow + 4 * 1000000;
  receive(sign(old, auth), old.sender_utime - kBehind + 61 * 1000000);
  EXPECT_EQ(rejected("stale_command"), 1u);
}

// A robot whose clock left the mission window (reset to 2000-01-01) says so.
TEST(OperatorClock, ARobotOutsideTheMissionWindowWarns) {
  Mission mission = testing::testMission();
  mission.not_before_utime = 1700000000000000;
  mission.not_after_utime = 1800000000000000;
  const Authenticator auth(testing::testKey(), mission, testing::testRoster(mission), testing::testRobotKeys());
  TeamLink link(testing::linkParams(0, 3), auth);
  CollectingSink sink;
  link.tick(1750000000000000, sink);
  EXPECT_TRUE(link.stats().clock_warning.empty()) << link.stats().clock_warning;
  link.tick(946684800000000, sink);  // 2000-01-01
  EXPECT_NE(link.stats().clock_warning.find("outside the mission window"), std::string::npos)
      << link.stats().clock_warning;
}

// Commands of the previous wire format (version 1: the mission-key MAC
// only) are refused as old_format, naming what to send them with.
TEST_F(OperatorLinkTest, RefusesTheOldFormatSayingHowToSendANewOne) {
  auto old = sign(command(Kind::kPause, 1, {}, 1), auth);
  const uint64_t v1 = 5774685891934839058ULL;  // operator_command_t version 1's fingerprint
  for (int i = 0; i < 8; ++i) old[i] = static_cast<uint8_t>(v1 >> (56 - 8 * i));
  old.resize(old.size() - kSignatureBytes);
  receive(old);
  EXPECT_EQ(rejected("old_format"), 1u);
  EXPECT_NE(link.stats().operator_last_rejected.find("--operator-key"), std::string::npos)
      << link.stats().operator_last_rejected;
}

// unik_operator as a process: its LCM URL is a file:// log in write mode
// (LCM's log provider records what is published), fed to a team link
// afterwards. Bad arguments: exit 2, usage, nothing sent (no log written).
TEST(UnikOperatorCli, SendsOneSignedCommandOrNothing) {
  char name[] = "/tmp/unik_operator_XXXXXX";
  const std::string dir = mkdtemp(name);
  std::string error;
  ASSERT_TRUE(TeamKey::generate(dir + "/team.key", &error)) << error;
  const Mission mission = Mission::fresh(nowMicros(), 3600.0, testing::testAuthorityKey().publicKey());
  ASSERT_TRUE(Mission::generate(dir + "/mission", mission, &error)) << error;
  ASSERT_TRUE(RobotKey::generate(dir + "/op.key", dir + "/op.key.pub", &error, KeyRole::kOperator)) << error;
  ASSERT_TRUE(RobotKey::generate(dir + "/gs.key", dir + "/gs.key.pub", &error, KeyRole::kObserver)) << error;
  ASSERT_TRUE(RobotKey::generate(dir + "/rogue.key", dir + "/rogue.key.pub", &error, KeyRole::kOperator)) << error;
  TeamKey key;
  ASSERT_TRUE(TeamKey::load(dir + "/team.key", &key, &error)) << error;
  RobotKey op, gs;
  ASSERT_TRUE(RobotKey::load(dir + "/op.key", &op, &error, KeyRole::kOperator)) << error;
  ASSERT_TRUE(RobotKey::load(dir + "/gs.key", &gs, &error, KeyRole::kObserver)) << error;
  Roster roster = testing::testRoster(mission);
  roster.operators = {{3, op.publicKey()}};  // operator 3: commands go out under its number
  roster.observers[1] = gs.publicKey();
  ASSERT_TRUE(Roster::generate(dir + "/roster", roster, key, mission, testing::testAuthorityKey(), &error)) << error;
  const std::string base = std::string(UNIK_OPERATOR_EXE) + " --key " + dir + "/team.key --sequence-file " + dir +
                           "/sequence --team 3 --grid 10x10 --lcm-url 'file://" + dir + "/";
  const std::string as_operator = " --operator-key " + dir + "/op.key ";
  int status = 0;
  std::string output = run(base + "sent.lcmlog?mode=w'" + as_operator + "no-go add 3,4", &status);
  ASSERT_EQ(status, 0) << output;
  EXPECT_NE(output.find("sent no-go add 3 4 (operator 3, sequence 1"), std::string::npos) << output;
  output = run(base + "sent2.lcmlog?mode=w'" + as_operator + "--confidence 0.9 reject 17", &status);
  ASSERT_EQ(status, 0) << output;
  EXPECT_NE(output.find("sequence 2"), std::string::npos) << output;
  for (const std::string& bad :
       {as_operator + "pause 3", as_operator + "pause", as_operator + "no-go add 100", as_operator + "halt 1",
        as_operator + "reject 1,2", as_operator + "--confidence 1.5 reject 1", as_operator + "--repeat 0 pause 1",
        as_operator + "--sender 1 pause 1", std::string(" pause 1"),  // no operator key
        " --operator-key " + dir + "/gs.key pause 1",                   // the observer's key
        " --operator-key " + dir + "/rogue.key pause 1",                // an operator key the roster lacks
        as_operator + "--next-sequence 2 pause 1"}) {                   // back: the file is at 2
    output = run(base + "bad.lcmlog?mode=w'" + bad, &status);
    EXPECT_EQ(status, 2) << bad << ": " << output;
    EXPECT_NE(output.find("usage: unik_operator"), std::string::npos) << bad;
    EXPECT_FALSE(std::filesystem::exists(dir + "/bad.lcmlog")) << bad << ": something was sent";
  }
  output = run(base + "bad.lcmlog?mode=w' pause 1", &status);
  EXPECT_NE(output.find("--operator-key is required"), std::string::npos) << output;
  output = run(base + "bad.lcmlog?mode=w' --operator-key " + dir + "/gs.key pause 1", &status);
  EXPECT_NE(output.find("is not an operator key"), std::string::npos) << output;
  // A lost sequence file: --next-sequence continues where the robots are.
  output = run(std::string(UNIK_OPERATOR_EXE) + " --key " + dir + "/team.key --sequence-file " + dir +
                   "/lost --lcm-url 'file://" + dir + "/sent3.lcmlog?mode=w'" + as_operator + "--next-sequence 3 resume all",
               &status);
  ASSERT_EQ(status, 0) << output;
  EXPECT_NE(output.find("(operator 3, sequence 3"), std::string::npos) << output;
  // What the robots receive: three copies of each, one applied.
  const Authenticator robot_auth(key, mission, roster, testing::testRobotKeys());
  TeamLink robot(testing::linkParams(2, 3), robot_auth);
  int events = 0;
  for (const char* log_name : {"/sent.lcmlog", "/sent2.lcmlog", "/sent3.lcmlog"}) {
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
  EXPECT_EQ(events, 9);
  const LinkStats s = robot.stats();
  EXPECT_EQ(s.operator_accepted, 3u);
  EXPECT_EQ(s.operator_duplicates, 6u);
  EXPECT_TRUE(s.operator_rejected.empty()) << countsJson(s.operator_rejected);
  OperatorCommand got;
  ASSERT_TRUE(robot.popOperatorCommand(&got));
  EXPECT_EQ(got.kind, Kind::kNoGoAdd);
  EXPECT_EQ(got.sender_id, 3);
  EXPECT_EQ(got.cells, (std::vector<int>{3, 4}));
  ASSERT_TRUE(robot.popOperatorCommand(&got));
  EXPECT_EQ(got.kind, Kind::kReject);
  EXPECT_EQ(got.cells, std::vector<int>{17});
  EXPECT_DOUBLE_EQ(got.confidence, 0.9);
  EXPECT_EQ(got.sequence, 2);
  ASSERT_TRUE(robot.popOperatorCommand(&got));
  EXPECT_EQ(got.kind, Kind::kResume);
  EXPECT_EQ(got.sequence, 3);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace unik::team
