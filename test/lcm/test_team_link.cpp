// TeamLink: every drop path counted by reason, dedupe, echoes, replay
// protection, and team scenarios on a simulated medium (loss, blackout,
// dropout, late joiner, adversary, duplicates and reordering).
#include <limits>
#include <set>

#include <gtest/gtest.h>

#include <unik_lcm/heartbeat_t.hpp>
#include <unik_lcm/measurement_t.hpp>
#include <unik_lcm/request_t.hpp>

#include "lcm_test_util.hpp"

namespace unik::team {
namespace {

using testing::Scene;
using testing::SimTeam;

using testing::CollectingSink;
using testing::heartbeatOf;
using testing::requestOf;

class TeamLinkTest : public ::testing::Test {
 protected:
  TeamMeasurement peerMeasurement(int robot, uint64_t seq) {
    return TeamMeasurement{scene.sense(robot, seq, rng), 1000 + robot, 5};
  }
  void receive(const std::vector<uint8_t>& bytes, const std::string& channel = "UNIK_TEAM_MEAS") {
    link.onPacket(channel, bytes.data(), bytes.size(), 10);
  }
  uint64_t peerRejected(int robot, const std::string& reason) {
    const LinkStats s = link.stats();
    auto it = s.peers.at(robot).rejected.find(reason);
    return it == s.peers.at(robot).rejected.end() ? 0 : it->second;
  }
  uint64_t unauthenticated(const std::string& reason) {
    const LinkStats s = link.stats();
    auto it = s.rejected_unauthenticated.find(reason);
    return it == s.rejected_unauthenticated.end() ? 0 : it->second;
  }

  Scene scene;
  Rng rng{21};
  Authenticator auth{testing::testKey(), testing::testMission(), testing::testRoster(), testing::testRobotKeys()};
  TeamLink link{testing::linkParams(0, 3), auth};
};

TEST_F(TeamLinkTest, HandsOnAPeerMeasurementOnceAndCountsDuplicates) {
  const TeamMeasurement m = peerMeasurement(1, 0);
  const auto bytes = testing::signedMeasurement(m, auth);
  receive(bytes);
  receive(bytes);
  receive(bytes);
  TeamMeasurement out;
  ASSERT_TRUE(link.popPeerMeasurement(&out));
  EXPECT_EQ(out.measurement.cells, m.measurement.cells);
  EXPECT_EQ(out.measurement.y, m.measurement.y);
  EXPECT_EQ(out.boot_epoch, m.boot_epoch);
  EXPECT_FALSE(link.popPeerMeasurement(&out));
  const LinkStats s = link.stats();
  EXPECT_EQ(s.peers.at(1).received, 1u);
  EXPECT_EQ(s.peers.at(1).duplicates, 2u);
  // Same sequence in a new epoch is a different measurement.
  TeamMeasurement restarted = m;
  restarted.boot_epoch += 1;
  receive(testing::signedMeasurement(restarted, auth));
  EXPECT_TRUE(link.popPeerMeasurement(&out));
}

TEST_F(TeamLinkTest, DropsOwnEchoes) {
  TeamMeasurement sent;
  std::string error;
  ASSERT_TRUE(link.offerOwn(scene.sense(0, 0, rng), 7, &sent, &error)) << error;
  CollectingSink sink;
  link.tick(20, sink);
  ASSERT_GE(sink.packets.size(), 2u);  // the measurement and a heartbeat
  for (const auto& [channel, bytes] : sink.packets) receive(bytes, channel);
  TeamMeasurement out;
  EXPECT_FALSE(link.popPeerMeasurement(&out));
  EXPECT_EQ(link.stats().own_echoes, sink.packets.size());
  EXPECT_EQ(link.stats().own_published, 1u);
}

TEST_F(TeamLinkTest, RefusesInvalidOwnMeasurementsWithTheCoreReason) {
  TeamMeasurement sent;
  std::string error;
  Measurement m = scene.sense(0, 0, rng);
  m.y[0] = std::nan("");
  EXPECT_FALSE(link.offerOwn(m, 7, &sent, &error));
  EXPECT_EQ(error.rfind("non_finite", 0), 0u) << error;
  m = scene.sense(1, 0, rng);
  EXPECT_FALSE(link.offerOwn(m, 7, &sent, &error));
  m = scene.sense(0, 3, rng);
  EXPECT_TRUE(link.offerOwn(m, 7, &sent, &error)) << error;
  EXPECT_FALSE(link.offerOwn(m, 7, &sent, &error));
  EXPECT_NE(error.find("already used"), std::string::npos);
}

TEST(TeamLinkEpochs, OwnMeasurementsKeepTheSensingNodesBootEpochAndAreCaughtUp) {
  // Robot 0's bridge shares under the epochs its sensing node stamped (0:
  // one that does not number its runs; 77: a restarted one), never its own.
  const Scene scene;
  Rng rng(3);
  const Authenticator auth(testing::testKey(), testing::testMission(), testing::testRoster(), testing::testRobotKeys());
  TeamLink sender(testing::linkParams(0, 2), auth);
  TeamLink receiver(testing::linkParams(1, 2), auth);
  std::string error;
  TeamMeasurement sent;
  std::vector<Measurement> taken;
  for (uint64_t seq = 0; seq < 3; ++seq) {
    taken.push_back(scene.sense(0, seq, rng));
    ASSERT_TRUE(sender.offerOwn(taken.back(), 0, 5, &sent, &error)) << error;
    EXPECT_EQ(sent.boot_epoch, 0);
  }
  EXPECT_FALSE(sender.offerOwn(taken[1], 0, 5, &sent, &error));
  EXPECT_NE(error.find("already used in boot epoch 0"), std::string::npos) << error;
  // A restarted sensing node numbers from 0 again under a new epoch: a new source.
  EXPECT_TRUE(sender.offerOwn(scene.sense(0, 0, rng), 77, 5, &sent, &error)) << error;
  EXPECT_FALSE(sender.offerOwn(taken[2], -1, 5, &sent, &error));
  EXPECT_NE(error.find("negative"), std::string::npos) << error;

  // The first publish round loses the second measurement of epoch 0.
  int64_t now = 1000000;
  CollectingSink out;
  sender.tick(now, out);
  int measurements = 0;
  for (const auto& [channel, bytes] : out.packets) {
    if (channel == "UNIK_TEAM_MEAS" && measurements++ == 1) continue;
    receiver.onPacket(channel, bytes.data(), bytes.size(), now);
  }
  ASSERT_EQ(measurements, 4);
  // Heartbeats list source (0, epoch 0); the receiver asks, the sender re-offers.
  for (int round = 0; round < 4; ++round) {
    now += 1100000;
    CollectingSink a, b;
    sender.tick(now, a);
    for (const auto& [channel, bytes] : a.packets) receiver.onPacket(channel, bytes.data(), bytes.size(), now);
    receiver.tick(now, b);
    for (const auto& [channel, bytes] : b.packets) sender.onPacket(channel, bytes.data(), bytes.size(), now);
  }
  std::set<std::pair<int64_t, uint64_t>> got;
  TeamMeasurement m;
  while (receiver.popPeerMeasurement(&m)) got.emplace(m.boot_epoch, m.measurement.sequence);
  EXPECT_EQ(got, (std::set<std::pair<int64_t, uint64_t>>{{0, 0}, {0, 1}, {0, 2}, {77, 0}}));
  const LinkStats s = receiver.stats();
  EXPECT_TRUE(s.rejectedAll().empty()) << s.rejectedAll().begin()->first;
  EXPECT_EQ(s.peers.at(0).gaps, 0u);
  EXPECT_GE(sender.stats().reoffers_sent, 1u);
}

TEST_F(TeamLinkTest, CountsEveryRejectedPacketByReason) {
  const auto good = testing::signedMeasurement(peerMeasurement(1, 0), auth);
  receive({good.begin(), good.begin() + 30});
  EXPECT_EQ(unauthenticated("too_short"), 1u);
  auto foreign = good;
  foreign[2] ^= 4;
  receive(foreign);
  EXPECT_EQ(unauthenticated("bad_fingerprint"), 1u);
  auto absurd = good;
  absurd[58] = 0x80;  // num_rows = -32768 + ...
  receive(absurd);
  EXPECT_EQ(unauthenticated("bad_length"), 1u);
  const Authenticator forger(testing::testKey(9), testing::testMission(), testing::testRoster(), testing::testRobotKeys());
  receive(testing::signedMeasurement(peerMeasurement(1, 1), forger));
  auto tampered = good;
  tampered[60] ^= 1;
  receive(tampered);
  EXPECT_EQ(unauthenticated("bad_mac"), 2u);
  receive(good, "SOMETHING_ELSE");
  EXPECT_EQ(unauthenticated("unknown_channel"), 1u);
  receive(good, "UNIK_TEAM_HEARTBEAT");  // a measurement on the heartbeat channel
  EXPECT_EQ(unauthenticated("bad_fingerprint"), 2u);

  // Signed (by a teammate holding the key) but with bad content: core names.
  TeamMeasurement nan = peerMeasurement(1, 2);
  nan.measurement.y[1] = std::nan("");
  receive(testing::signedMeasurement(nan, auth));
  EXPECT_EQ(peerRejected(1, "non_finite"), 1u);
  TeamMeasurement off = peerMeasurement(2, 0);
  off.measurement.cells[0] = 100;
  receive(testing::signedMeasurement(off, auth));
  EXPECT_EQ(peerRejected(2, "cell_off_grid"), 1u);
  TeamMeasurement bad_y = peerMeasurement(2, 1);
  bad_y.measurement.y[0] = 1.5;
  receive(testing::signedMeasurement(bad_y, auth));
  EXPECT_EQ(peerRejected(2, "value_out_of_range"), 1u);
  TeamMeasurement stranger = peerMeasurement(1, 3);
  stranger.measurement.agent_id = 7;
  receive(testing::signedMeasurement(stranger, auth));
  EXPECT_EQ(link.stats().rejected_foreign.at("unknown_robot"), 1u);
  TeamMeasurement far = peerMeasurement(1, 4);
  far.measurement.sequence = uint64_t{1} << 30;
  receive(testing::signedMeasurement(far, auth));
  EXPECT_EQ(peerRejected(1, "out_of_window"), 1u);
  unik_lcm::measurement_t newer;
  std::string error;
  ASSERT_TRUE(toLcm(peerMeasurement(1, 5), &newer, &error));
  newer.version = unik_lcm::measurement_t::VERSION + 1;
  receive(testing::signedPacket(newer, "UNIK_TEAM_MEAS", auth));
  EXPECT_EQ(peerRejected(1, "bad_version"), 1u);

  TeamMeasurement out;
  EXPECT_FALSE(link.popPeerMeasurement(&out)) << "nothing rejected may reach the estimator";
  EXPECT_EQ(link.stats().rejectedAll().size(), 11u);
}

TEST_F(TeamLinkTest, RejectsReplayedHeartbeatsAndRequests) {
  TeamLink peer(testing::linkParams(1, 3), auth);
  CollectingSink sink;
  peer.tick(100, sink);  // heartbeat 0
  ASSERT_EQ(sink.packets.size(), 1u);
  const auto first = sink.packets[0];
  receive(first.second, first.first);
  receive(first.second, first.first);
  EXPECT_EQ(peerRejected(1, "replayed"), 1u);
  EXPECT_EQ(link.stats().peers.at(1).heartbeats, 1u);
  EXPECT_EQ(link.stats().peers.at(1).last_heard_us, 10);
  sink.packets.clear();
  peer.tick(100 + 1000000, sink);  // heartbeat 1
  receive(sink.packets.at(0).second, sink.packets.at(0).first);
  receive(first.second, first.first);  // the old one again
  EXPECT_EQ(peerRejected(1, "replayed"), 2u);
  EXPECT_EQ(link.stats().peers.at(1).heartbeats, 2u);
}

// Heartbeat v3: a peer's pose, mission state, operator sequence and its own
// measurement count (own sequences held) arrive with its heartbeat; v5: the
// declared state and its belief's P(done).
TEST_F(TeamLinkTest, HeartbeatsCarryThePeersStatus) {
  TeamLink peer(testing::linkParams(1, 3), auth);
  std::string error;
  for (uint64_t seq = 0; seq < 3; ++seq) {
    ASSERT_TRUE(peer.offerOwn(scene.sense(1, seq, rng), 5, nullptr, &error)) << error;
  }
  RobotStatus status;
  status.pose_valid = true;
  status.x = 2.5;
  status.y = -1.25;
  status.yaw = 0.75;
  status.mission_state = kMissionStateDeclared;
  status.probability_done = 0.96875;  // a float exactly
  status.measurements_own = 999;  // ignored: the link counts what it holds
  status.operator_sequence = 42;  // ignored too: the link reports the operator commands it accepted
  peer.setOwnStatus(status);
  CollectingSink sink;
  peer.tick(100, sink);
  EXPECT_FALSE(link.stats().peers.at(1).has_status);
  for (const auto& [channel, bytes] : sink.packets) receive(bytes, channel);
  const PeerStats got = link.stats().peers.at(1);
  ASSERT_TRUE(got.has_status);
  EXPECT_TRUE(got.status.pose_valid);
  EXPECT_EQ(got.status.x, 2.5);
  EXPECT_EQ(got.status.y, -1.25);
  EXPECT_EQ(got.status.yaw, 0.75);
  EXPECT_EQ(got.status.mission_state, kMissionStateDeclared);
  EXPECT_STREQ(missionStateName(got.status.mission_state), "declared");
  EXPECT_EQ(got.status.probability_done, 0.96875);
  EXPECT_EQ(got.status.measurements_own, 3);
  EXPECT_EQ(got.status.operator_sequence, 0);
  EXPECT_EQ(got.status_utime, 100);
}

// A heartbeat whose status fields are out of range is refused, counted
// bad_status, and changes nothing (not even the peer's last heard time).
TEST_F(TeamLinkTest, RefusesHeartbeatsWithABadStatus) {
  std::vector<unik_lcm::heartbeat_t> bad(7, heartbeatOf(1, 5, 0, 1000));
  bad[0].mission_state = 8;
  bad[1].pose_valid = 1;
  bad[1].x = std::numeric_limits<double>::quiet_NaN();
  bad[2].pose_valid = 2;
  bad[3].operator_sequence = -1;
  bad[4].probability_done = 1.5f;
  bad[5].probability_done = std::numeric_limits<float>::quiet_NaN();
  bad[6].probability_done = -0.5f;  // only -1 means unknown
  for (const auto& hb : bad) receive(testing::signedPacket(hb, "UNIK_TEAM_HEARTBEAT", auth), "UNIK_TEAM_HEARTBEAT");
  EXPECT_EQ(peerRejected(1, "bad_status"), 7u);
  EXPECT_EQ(link.stats().peers.at(1).heartbeats, 0u);
  EXPECT_FALSE(link.stats().peers.at(1).has_status);
  // The same counter with a good status is still accepted: nothing was consumed.
  receive(testing::signedPacket(heartbeatOf(1, 5, 0, 1000), "UNIK_TEAM_HEARTBEAT", auth), "UNIK_TEAM_HEARTBEAT");
  EXPECT_EQ(link.stats().peers.at(1).heartbeats, 1u);
  EXPECT_EQ(link.stats().peers.at(1).status.mission_state, kMissionStateUnknown);
  EXPECT_FALSE(link.stats().peers.at(1).status.pose_valid);
}

TEST_F(TeamLinkTest, AFullInboundQueueLosesNothing) {
  TeamLinkParams params = testing::linkParams(0, 2);
  params.inbound_capacity = 2;
  TeamLink small(params, auth);
  TeamLink sender(testing::linkParams(1, 2), auth);
  std::string error;
  for (uint64_t q = 0; q < 5; ++q) {
    ASSERT_TRUE(sender.offerOwn(scene.sense(1, q, rng), 1, nullptr, &error)) << error;
  }
  CollectingSink wire;
  sender.tick(1, wire);
  for (const auto& [channel, bytes] : wire.packets) small.onPacket(channel, bytes.data(), bytes.size(), 2);
  EXPECT_EQ(small.stats().peers.at(1).rejected.at("queue_full"), 3u);
  EXPECT_EQ(small.stats().peers.at(1).gaps, 3u);
  // The estimator drains; the next request round fetches the rest.
  std::vector<uint64_t> got;
  TeamMeasurement m;
  int64_t now = 1000;
  for (int round = 0; round < 5 && got.size() < 5; ++round, now += 1100000) {
    while (small.popPeerMeasurement(&m)) got.push_back(m.measurement.sequence);
    CollectingSink request;
    small.tick(now, request);
    for (const auto& [c, b] : request.packets) sender.onPacket(c, b.data(), b.size(), now);
    CollectingSink answer;
    sender.tick(now + 600000, answer);
    for (const auto& [c, b] : answer.packets) small.onPacket(c, b.data(), b.size(), now + 600000);
    while (small.popPeerMeasurement(&m)) got.push_back(m.measurement.sequence);
  }
  std::sort(got.begin(), got.end());
  EXPECT_EQ(got, (std::vector<uint64_t>{0, 1, 2, 3, 4}));
  EXPECT_EQ(small.stats().peers.at(1).gaps, 0u);
}

TEST_F(TeamLinkTest, ReoffersStayWithinTheBandwidthBudget) {
  TeamLinkParams params = testing::linkParams(1, 2);
  params.budget_bytes_per_s = 5000;
  TeamLink holder(params, auth);
  std::string error;
  for (uint64_t q = 0; q < 200; ++q) ASSERT_TRUE(holder.offerOwn(scene.sense(1, q, rng), 1, nullptr, &error));
  CollectingSink first;
  holder.tick(1, first);  // own publishes are never held back
  const std::vector<uint8_t> bytes =
      testing::signedPacket(requestOf(0, 0, {{1, params.boot_epoch, 0, 200}}, 1000), "UNIK_TEAM_REQUEST", auth);
  holder.onPacket("UNIK_TEAM_REQUEST", bytes.data(), bytes.size(), 2000000);
  size_t reoffered_bytes = 0, bytes_in_first_10s = 0;
  for (int64_t t = 2000000; t <= 32000000; t += 20000) {  // 30 s
    CollectingSink sink;
    holder.tick(t, sink);
    for (const auto& [c, b] : sink.packets) {
      if (c != "UNIK_TEAM_MEAS") continue;
      reoffered_bytes += b.size();
      if (t < 12000000) bytes_in_first_10s += b.size();
    }
  }
  const LinkStats s = holder.stats();
  EXPECT_EQ(s.reoffers_sent, 200u);
  EXPECT_EQ(s.budget_bytes_sent, reoffered_bytes);
  // 10 s at 5 kB/s, one second of burst, one packet of overdraft.
  const size_t largest = measurementPacketSize(64, testing::kTestRosterRobots - 1);
  EXPECT_LE(bytes_in_first_10s, 5000u * 10 + 5000 + largest);
  EXPECT_GE(bytes_in_first_10s, 5000u * 10 - largest);
}

TEST_F(TeamLinkTest, CountsFailedPublishes) {
  std::string error;
  ASSERT_TRUE(link.offerOwn(scene.sense(0, 0, rng), 7, nullptr, &error));
  CollectingSink sink;
  sink.fail = true;
  link.tick(5, sink);
  EXPECT_EQ(link.stats().publish_failed, 2u);
  EXPECT_EQ(link.stats().own_published, 0u);
}

// ---- Issue 14: missions, epochs, fairness, re-offers ----

// Finding 1: with the same long-lived team key, a recording of another
// mission is refused before its tag is checked, counted as wrong_mission.
TEST_F(TeamLinkTest, RefusesEveryPacketOfAnotherMissionWithTheSameTeamKey) {
  const Authenticator last_month(testing::testKey(), testing::testMission(7), testing::testRoster(testing::testMission(7)), testing::testRobotKeys());
  TeamLink old_peer(testing::linkParams(1, 3), last_month);
  std::string error;
  for (int i = 0; i < 50; ++i) {
    receive(testing::signedMeasurement(peerMeasurement(1 + i % 2, static_cast<uint64_t>(i)), last_month));
  }
  CollectingSink sink;
  ASSERT_TRUE(old_peer.offerOwn(scene.sense(1, 0, rng), 11, nullptr, &error)) << error;
  old_peer.tick(100, sink);
  for (const auto& [channel, bytes] : sink.packets) receive(bytes, channel);
  TeamMeasurement out;
  EXPECT_FALSE(link.popPeerMeasurement(&out));
  EXPECT_EQ(unauthenticated("wrong_mission"), 50u + sink.packets.size());
  EXPECT_EQ(link.stats().peers.at(1).heartbeats, 0u);
  // A packet relabelled with this mission's id does not verify either.
  auto relabelled = testing::signedMeasurement(peerMeasurement(1, 99), last_month);
  std::copy(auth.mission().id.begin(), auth.mission().id.end(), relabelled.begin() + kMissionIdOffset);
  receive(relabelled);
  EXPECT_EQ(unauthenticated("bad_mac"), 1u);
}

// Finding 1: timestamps outside the mission's window are refused.
TEST(TeamLinkMission, RefusesTimestampsOutsideTheMissionWindow) {
  Mission mission = testing::testMission();
  mission.not_before_utime = 1000000;
  mission.not_after_utime = 2000000;
  const Authenticator auth(testing::testKey(), mission, testing::testRoster(mission), testing::testRobotKeys());
  TeamLink link(testing::linkParams(0, 2), auth);
  Scene scene;
  Rng rng(3);
  uint64_t seq = 0;
  for (int64_t utime : {int64_t{999999}, int64_t{1500000}, int64_t{2000001}}) {
    const auto bytes = testing::signedMeasurement(TeamMeasurement{scene.sense(1, seq++, rng), 5, utime}, auth);
    link.onPacket("UNIK_TEAM_MEAS", bytes.data(), bytes.size(), 1500000);
  }
  TeamMeasurement out;
  ASSERT_TRUE(link.popPeerMeasurement(&out));
  EXPECT_EQ(out.sender_utime, 1500000);
  EXPECT_FALSE(link.popPeerMeasurement(&out));
  EXPECT_EQ(link.stats().peers.at(1).rejected.at("outside_mission_window"), 2u);
  TeamLink peer(testing::linkParams(1, 2), auth);
  CollectingSink sink;
  peer.tick(3000000, sink);  // a heartbeat stamped after the mission
  for (const auto& [channel, bytes] : sink.packets) link.onPacket(channel, bytes.data(), bytes.size(), 1500000);
  EXPECT_EQ(link.stats().peers.at(1).rejected.at("outside_mission_window"), 3u);
}

// Finding 3: old epochs of a robot never lock out its new one; the least
// recently active is evicted.
TEST_F(TeamLinkTest, EvictsTheLeastRecentlyActiveEpochInsteadOfRefusingANewOne) {
  TeamLinkParams params = testing::linkParams(0, 3);
  params.max_epochs_per_robot = 4;
  TeamLink small(params, auth);
  for (int64_t epoch = 1; epoch <= 4; ++epoch) {  // replayed old epochs, epoch 1 heard last
    const auto bytes = testing::signedMeasurement(TeamMeasurement{scene.sense(1, 0, rng), epoch, 5}, auth);
    small.onPacket("UNIK_TEAM_MEAS", bytes.data(), bytes.size(), epoch == 1 ? 500 : 100 + epoch);
  }
  const auto today = testing::signedMeasurement(TeamMeasurement{scene.sense(1, 0, rng), 99, 5}, auth);
  small.onPacket("UNIK_TEAM_MEAS", today.data(), today.size(), 1000);
  TeamMeasurement out;
  int handed = 0;
  while (small.popPeerMeasurement(&out)) ++handed;
  EXPECT_EQ(handed, 5);
  const LinkStats s = small.stats();
  EXPECT_EQ(s.epochs_evicted, 1u);
  EXPECT_EQ(s.peers.at(1).rejected.count("too_many_epochs"), 0u);
  std::set<int64_t> epochs;
  for (const auto& source : small.sources()) epochs.insert(source.boot_epoch);
  EXPECT_EQ(epochs, (std::set<int64_t>{1, 3, 4, 99}));  // epoch 2 was the least recently active
}

// Finding 3: a replayed duplicate never suppresses the re-offer a teammate asked for.
TEST_F(TeamLinkTest, AReplayedDuplicateDoesNotSuppressAGenuineReoffer) {
  const auto bytes = testing::signedMeasurement(peerMeasurement(1, 0), auth);
  link.onPacket("UNIK_TEAM_MEAS", bytes.data(), bytes.size(), 1000000);
  const auto request = testing::signedPacket(requestOf(2, 9000000, {{1, 1001, 0, 1}}), "UNIK_TEAM_REQUEST", auth);
  link.onPacket("UNIK_TEAM_REQUEST", request.data(), request.size(), 9000000);
  link.onPacket("UNIK_TEAM_MEAS", bytes.data(), bytes.size(), 9000000);  // the attacker's copy
  CollectingSink sink;
  link.tick(9000100, sink);
  size_t reoffers = 0;
  for (const auto& [channel, b] : sink.packets) reoffers += channel == "UNIK_TEAM_MEAS" && b == bytes;
  EXPECT_EQ(reoffers, 1u);
  EXPECT_EQ(link.stats().reoffers_sent, 1u);
}

std::vector<std::tuple<int, int64_t, int32_t, int32_t>> requestedRanges(const CollectingSink& sink) {
  std::vector<std::tuple<int, int64_t, int32_t, int32_t>> ranges;
  for (const auto& [channel, bytes] : sink.packets) {
    if (channel != "UNIK_TEAM_REQUEST") continue;
    unik_lcm::request_t req;
    req.decode(bytes.data(), 0, static_cast<int>(bytes.size()));
    for (const auto& r : req.ranges) ranges.emplace_back(r.robot_id, r.boot_epoch, r.first, r.count);
  }
  return ranges;
}

// Finding 3: gaps of a replayed old epoch do not starve today's gaps.
TEST_F(TeamLinkTest, RequestsAreFairAcrossSources) {
  for (int seq = 1; seq < 200; seq += 2) {  // 100 gaps in an old epoch of robot 1
    const auto b = testing::signedMeasurement(TeamMeasurement{scene.sense(1, static_cast<uint64_t>(seq), rng), 3, 5}, auth);
    link.onPacket("UNIK_TEAM_MEAS", b.data(), b.size(), 1000);
  }
  const auto today = testing::signedMeasurement(TeamMeasurement{scene.sense(1, 1, rng), 4000, 5}, auth);
  link.onPacket("UNIK_TEAM_MEAS", today.data(), today.size(), 1000);
  CollectingSink sink;
  link.tick(2000, sink);
  const auto ranges = requestedRanges(sink);
  ASSERT_FALSE(ranges.empty());
  EXPECT_EQ(std::count(ranges.begin(), ranges.end(), std::make_tuple(1, int64_t{4000}, 0, 1)), 1)
      << "today's gap was not requested";
  size_t old_ranges = 0;
  for (const auto& r : ranges) old_ranges += std::get<1>(r) == 3;
  EXPECT_LE(old_ranges, static_cast<size_t>(TeamLinkParams().request_ranges_per_source));
}

// Finding 3: a source nobody advertises any more is no longer requested.
TEST_F(TeamLinkTest, SourcesNobodyAdvertisesExpire) {
  const auto bytes = testing::signedPacket(heartbeatOf(2, 5, 0, 1000, {{1, 77, 10, 10}}), "UNIK_TEAM_HEARTBEAT", auth);
  link.onPacket("UNIK_TEAM_HEARTBEAT", bytes.data(), bytes.size(), 1000);
  CollectingSink soon, later;
  link.tick(2000000, soon);
  EXPECT_EQ(requestedRanges(soon).size(), 1u);
  link.tick(1000 + static_cast<int64_t>(TeamLinkParams().source_expiry_s * 1e6) + 2000000, later);
  EXPECT_TRUE(requestedRanges(later).empty());
}

// ... while a source that teammates keep advertising stays requested, gaps
// in the middle included.
TEST_F(TeamLinkTest, AnAdvertisedSourceWithAGapStaysRequested) {
  for (uint64_t seq = 0; seq < 10; ++seq) {
    if (seq == 5) continue;
    const auto b = testing::signedMeasurement(TeamMeasurement{scene.sense(1, seq, rng), 1001, 5}, auth);
    link.onPacket("UNIK_TEAM_MEAS", b.data(), b.size(), 1000);
  }
  const int64_t expiry_us = static_cast<int64_t>(TeamLinkParams().source_expiry_s * 1e6);
  for (int64_t k = 1; k <= 4; ++k) {
    const auto bytes =
        testing::signedPacket(heartbeatOf(2, 5, k, k * expiry_us / 2, {{1, 1001, 10, 10}}), "UNIK_TEAM_HEARTBEAT", auth);
    link.onPacket("UNIK_TEAM_HEARTBEAT", bytes.data(), bytes.size(), k * expiry_us / 2);
  }
  CollectingSink sink;
  link.tick(2 * expiry_us + 1000, sink);
  const auto ranges = requestedRanges(sink);
  EXPECT_EQ(std::count(ranges.begin(), ranges.end(), std::make_tuple(1, int64_t{1001}, 5, 1)), 1);
}

// Finding 7 (cost): answering a request walks what is stored, not the range.
TEST_F(TeamLinkTest, ARequestQueuesOnlyWhatIsStoredInItsRanges) {
  for (uint64_t seq : {0u, 5000u, 300000u}) {
    const auto b = testing::signedMeasurement(TeamMeasurement{scene.sense(1, seq, rng), 1001, 5}, auth);
    link.onPacket("UNIK_TEAM_MEAS", b.data(), b.size(), 1000);
  }
  std::vector<unik_lcm::seq_range_t> ranges;
  for (int i = 0; i < unik_lcm::request_t::MAX_RANGES; ++i) {
    ranges.push_back({1, 1001, i * unik_lcm::request_t::MAX_COUNT, unik_lcm::request_t::MAX_COUNT});
  }
  const auto request = testing::signedPacket(requestOf(2, 2000, ranges), "UNIK_TEAM_REQUEST", auth);
  link.onPacket("UNIK_TEAM_REQUEST", request.data(), request.size(), 2000);
  CollectingSink sink;
  link.tick(3000, sink);
  EXPECT_EQ(link.stats().reoffers_sent, 2u);  // 0 and 5000; 300000 lies beyond 64 * 4096
}

// Restoring from a durable log: only packets that verify under this
// mission's key are held, and re-offered as those very bytes.
TEST_F(TeamLinkTest, RestoresOnlyVerifiedPacketsAndReoffersTheirOwnBytes) {
  std::string error;
  const auto genuine = testing::signedMeasurement(peerMeasurement(1, 0), auth);
  EXPECT_TRUE(link.restore(genuine, &error)) << error;
  const Authenticator forger(testing::testKey(9), testing::testMission(), testing::testRoster(), testing::testRobotKeys());
  EXPECT_FALSE(link.restore(testing::signedMeasurement(peerMeasurement(1, 1), forger), &error));
  EXPECT_NE(error.find("bad_mac"), std::string::npos) << error;
  const Authenticator other_mission(testing::testKey(), testing::testMission(5), testing::testRoster(testing::testMission(5)), testing::testRobotKeys());
  EXPECT_FALSE(link.restore(testing::signedMeasurement(peerMeasurement(1, 2), other_mission), &error));
  EXPECT_NE(error.find("wrong_mission"), std::string::npos) << error;
  std::vector<uint8_t> unsigned_packet;
  ASSERT_TRUE(encodeMeasurement(peerMeasurement(2, 0), "UNIK_TEAM_MEAS", nullptr, &unsigned_packet, &error));
  EXPECT_FALSE(link.restore(unsigned_packet, &error));
  TeamMeasurement out;
  EXPECT_FALSE(link.popPeerMeasurement(&out));
  EXPECT_EQ(link.stats().stored, 1u);
}

// ---- Team scenarios on the simulated medium ----

// Every robot ends with the whole team's measurements, each integrated once.
void expectEveryoneHasEverything(SimTeam& team, int robots, int expected_total) {
  for (int r = 0; r < robots; ++r) {
    const auto& got = team.robot(r).integrated;
    std::set<std::tuple<int, int64_t, uint64_t>> keys;
    for (const auto& m : got) keys.emplace(m.measurement.agent_id, m.boot_epoch, m.measurement.sequence);
    EXPECT_EQ(keys.size(), got.size()) << "robot " << r << " integrated a measurement twice";
    EXPECT_EQ(static_cast<int>(got.size()), expected_total) << "robot " << r;
  }
}

// UnIK's updates commute in exact arithmetic; robots integrate the same
// measurements in different orders, which moves the posterior by ~1e-5 in
// floating point after a hundred updates. One measurement more or less moves
// it by far more than this tolerance (checked below).
constexpr double kOrderTolerance = 1e-4;

void expectSameBeliefs(SimTeam& team, const std::vector<int>& robots, double tolerance) {
  const Eigen::VectorXd reference = team.robot(robots[0]).estimator->mean();
  for (int r : robots) {
    const Eigen::VectorXd mean = team.robot(r).estimator->mean();
    EXPECT_LT((mean - reference).cwiseAbs().maxCoeff(), tolerance) << "robot " << r;
    EXPECT_LT((team.robot(r).estimator->varianceDiagonal() -
               team.robot(robots[0]).estimator->varianceDiagonal())
                  .cwiseAbs()
                  .maxCoeff(),
              tolerance);
  }
}

TEST(TeamScenario, ThreeRobotsAtThirtyPercentLossAllCatchUp) {
  const Scene scene;
  SimTeam::Options o;
  o.robots = 3;
  o.loss = 0.3;
  o.measurements_per_robot = 40;
  SimTeam team(o, scene);
  team.runUntil(15000000);
  expectEveryoneHasEverything(team, 3, 120);
  expectSameBeliefs(team, {0, 1, 2}, kOrderTolerance);
  for (int r = 0; r < 3; ++r) {
    EXPECT_TRUE(fullRecovery(team.robot(r).estimator->mean(), scene.world.targets)) << "robot " << r;
    EXPECT_GT(team.robot(r).link.stats().requests_sent, 0u);
  }
}

TEST(TeamScenario, BeliefsConvergeAfterABlackout) {
  const Scene scene;
  SimTeam::Options o;
  o.robots = 3;
  o.measurements_per_robot = 60;   // 6 s of measuring
  o.blackout_start_us = 1000000;   // from 1 s
  o.blackout_end_us = 31000000;    // for 30 s
  SimTeam team(o, scene);
  team.runUntil(30000000);
  EXPECT_LT(team.robot(0).integrated.size(), 120u) << "the blackout cut the robots off";
  team.runUntil(40000000);
  expectEveryoneHasEverything(team, 3, 180);
  expectSameBeliefs(team, {0, 1, 2}, kOrderTolerance);
}

TEST(TeamScenario, FourRobotsOneKilledTheOtherThreeRecover) {
  const Scene scene;
  SimTeam::Options o;
  o.robots = 4;
  o.loss = 0.2;
  o.measurements_per_robot = 40;
  o.stop_us = {-1, -1, 2000000, -1};  // robot 2 dies after 2 s (20 of its measurements)
  SimTeam team(o, scene);
  team.runUntil(15000000);
  const int robot2 = team.robot(2).taken;
  EXPECT_LT(robot2, 40);
  // Whatever of robot 2's measurements reached anyone reaches everyone.
  std::set<uint64_t> seen_of_2;
  for (int r : {0, 1, 3}) {
    for (const auto& m : team.robot(r).integrated) {
      if (m.measurement.agent_id == 2) seen_of_2.insert(m.measurement.sequence);
    }
  }
  expectEveryoneHasEverything(team, 0, 0);
  for (int r : {0, 1, 3}) {
    EXPECT_EQ(static_cast<int>(team.robot(r).integrated.size()), 120 + static_cast<int>(seen_of_2.size()));
    EXPECT_TRUE(fullRecovery(team.robot(r).estimator->mean(), scene.world.targets)) << "robot " << r;
  }
  EXPECT_GE(static_cast<int>(seen_of_2.size()), robot2 - 2);
  expectSameBeliefs(team, {0, 1, 3}, kOrderTolerance);
}

TEST(TeamScenario, ALateJoinerCatchesUp) {
  const Scene scene;
  SimTeam::Options o;
  o.robots = 3;
  o.measurements_per_robot = 30;
  o.start_us = {0, 0, 8000000};  // robot 2 joins after the others finished
  SimTeam team(o, scene);
  team.runUntil(20000000);
  expectEveryoneHasEverything(team, 3, 90);
  const auto sources = team.robot(2).link.sources();
  ASSERT_EQ(sources.size(), 3u);
  for (const auto& s : sources) {
    EXPECT_EQ(s.held, 30) << "robot " << s.robot_id;
    EXPECT_EQ(s.contiguous, 30);
    EXPECT_EQ(s.known_next, 30);
  }
  expectSameBeliefs(team, {0, 1, 2}, kOrderTolerance);
}

TEST(TeamScenario, DuplicatedAndShuffledDeliveryGivesTheSamePosterior) {
  const Scene scene;
  SimTeam::Options clean;
  clean.robots = 3;
  SimTeam reference(clean, scene);
  reference.runUntil(10000000);
  SimTeam::Options messy = clean;
  messy.duplicate = 1.0;  // every packet twice
  messy.reorder = 0.8;    // most of them late, out of order
  SimTeam team(messy, scene);
  team.runUntil(10000000);
  expectEveryoneHasEverything(team, 3, 120);
  for (int r = 0; r < 3; ++r) {
    EXPECT_GE(team.robot(r).link.stats().duplicates(), 80u);
    const double diff = (team.robot(r).estimator->mean() - reference.robot(r).estimator->mean())
                            .cwiseAbs()
                            .maxCoeff();
    EXPECT_LT(diff, kOrderTolerance) << "robot " << r;
  }
  // The tolerance tells sets apart: leaving out any one measurement moves
  // the posterior by more.
  const auto& all = reference.robot(0).integrated;
  for (size_t skip = 0; skip < all.size(); skip += 7) {
    auto partial = makeEstimator(InferenceMethod::kUnik, scene.grid, MethodParams());
    for (size_t i = 0; i < all.size(); ++i) {
      if (i != skip) partial->integrate(all[i].measurement);
    }
    EXPECT_GT((partial->mean() - reference.robot(0).estimator->mean()).cwiseAbs().maxCoeff(),
              10 * kOrderTolerance)
        << "without measurement " << skip;
  }
}

TEST(TeamScenario, AnAdversaryChangesNoBelief) {
  const Scene scene;
  SimTeam::Options o;
  o.robots = 3;
  SimTeam reference(o, scene);
  reference.runUntil(6000000);
  SimTeam team(o, scene);
  Rng rng(99);
  const Authenticator forger(testing::testKey(42), testing::testMission(), testing::testRoster(), testing::testRobotKeys());
  std::vector<std::vector<uint8_t>> junk;
  for (int i = 0; i < 300; ++i) {
    TeamMeasurement fake{scene.sense(static_cast<int>(rng.uniformInt(3)), rng.uniformInt(40), rng), 1000, 1};
    fake.boot_epoch = 1000 + fake.measurement.agent_id;  // a real epoch: collides with true ids
    std::fill(fake.measurement.y.begin(), fake.measurement.y.end(), 1.0);
    auto bytes = testing::signedMeasurement(fake, forger);
    if (i % 3 == 1) bytes[40 + rng.uniformInt(bytes.size() - 40)] ^= 0xff;
    if (i % 3 == 2) bytes.resize(rng.uniformInt(bytes.size()));
    junk.push_back(bytes);
  }
  for (int64_t t = 0; t < 6000000; t += 100000) {
    team.runUntil(t + 100000);
    for (int i = 0; i < 5; ++i) {
      team.inject("UNIK_TEAM_MEAS", junk[rng.uniformInt(junk.size())]);
      team.inject(i % 2 ? "UNIK_TEAM_HEARTBEAT" : "UNIK_TEAM_REQUEST", junk[rng.uniformInt(junk.size())]);
    }
  }
  for (int r = 0; r < 3; ++r) {
    EXPECT_EQ((team.robot(r).estimator->mean() - reference.robot(r).estimator->mean()).cwiseAbs().maxCoeff(), 0.0);
    const Counts rejected = team.robot(r).link.stats().rejectedAll();
    uint64_t total = 0;
    for (const auto& [reason, n] : rejected) total += n;
    EXPECT_EQ(total, 600u) << "every injected packet is counted";
  }
}

TEST_F(TeamLinkTest, EstimatesLinkLossFromHeartbeatCounters) {
  TeamLink peer(testing::linkParams(1, 3), auth);
  CollectingSink sink;
  // Heartbeats 0..9, one per second; 2, 5 and 6 are lost on the way.
  for (int k = 0; k < 10; ++k) {
    sink.packets.clear();
    peer.tick(100 + int64_t{k} * 1000000, sink);
    ASSERT_EQ(sink.packets.size(), 1u);
    if (k == 2 || k == 5 || k == 6) continue;
    receive(sink.packets[0].second, sink.packets[0].first);
    if (k == 0) {
      EXPECT_EQ(link.stats().peers.at(1).heartbeat_loss.loss(), -1.0) << "one heartbeat: unknown";
    }
  }
  const HeartbeatLoss& loss = link.stats().peers.at(1).heartbeat_loss;
  EXPECT_EQ(loss.heard, 7u);
  EXPECT_DOUBLE_EQ(loss.loss(), 3.0 / 10.0);
  EXPECT_EQ(link.stats().peers.at(2).heartbeat_loss.loss(), -1.0) << "never heard";
}

TEST(HeartbeatLossEstimate, ANewEpochRestartsTheCount) {
  HeartbeatLoss loss;
  loss.note(5, 0);
  loss.note(5, 3);  // 1 and 2 lost: 2 of 4
  EXPECT_DOUBLE_EQ(loss.loss(), 0.5);
  loss.note(9, 0);  // the peer restarted
  EXPECT_EQ(loss.loss(), -1.0);
  loss.note(9, 1);
  EXPECT_DOUBLE_EQ(loss.loss(), 0.0);
}

TEST_F(TeamLinkTest, AnObserverReceivesEverythingAndSendsNothing) {
  TeamLink observer(testing::linkParams(-1, 3), auth);
  EXPECT_TRUE(observer.params().observer());
  EXPECT_EQ(observer.stats().peers.size(), 3u) << "every robot of the team is a peer";
  TeamLink robot(testing::linkParams(1, 3), auth);
  TeamMeasurement sent;
  std::string error;
  ASSERT_TRUE(robot.offerOwn(scene.sense(1, 0, rng), 7, &sent, &error)) << error;
  CollectingSink from_robot;
  robot.tick(100, from_robot);  // the measurement and a heartbeat
  ASSERT_EQ(from_robot.packets.size(), 2u);
  for (const auto& [channel, bytes] : from_robot.packets) {
    observer.onPacket(channel, bytes.data(), bytes.size(), 200);
  }
  TeamMeasurement out;
  ASSERT_TRUE(observer.popPeerMeasurement(&out));
  EXPECT_EQ(out.measurement.agent_id, 1);
  EXPECT_EQ(observer.stats().peers.at(1).heartbeats, 1u);
  // Own measurements are refused, and no tick publishes anything, even after
  // a request that asks for what it holds.
  EXPECT_FALSE(observer.offerOwn(scene.sense(0, 1, rng), 7, &sent, &error));
  EXPECT_NE(error.find("observer"), std::string::npos) << error;
  const auto ask = testing::signedPacket(requestOf(2, 300, {{1, sent.boot_epoch, 0, 1}}), "UNIK_TEAM_REQUEST", auth);
  observer.onPacket("UNIK_TEAM_REQUEST", ask.data(), ask.size(), 300);
  CollectingSink from_observer;
  for (int k = 0; k < 5; ++k) observer.tick(400 + int64_t{k} * 1000000, from_observer);
  EXPECT_TRUE(from_observer.packets.empty());
  EXPECT_EQ(observer.stats().heartbeats_sent, 0u);
}

}  // namespace
}  // namespace unik::team

namespace unik::team {
namespace {

// Finding 7: a thief holding everything robot 2 holds (team key, mission,
// roster, robot 2's secret key) signs packets that name robot 1. The tag
// verifies (it has the team key); robot 1's signature cannot be made.
TEST_F(TeamLinkTest, AStolenKeyOfRobotTwoCannotGetAMeasurementAcceptedAsRobotOnes) {
  // The thief's own roster says robot 1's key is robot 2's: its
  // Authenticator then signs "robot 1" packets with robot 2's secret key.
  Roster forged = testing::testRoster();
  forged.keys[1] = testing::testRobotKey(2).publicKey();
  forged.keys[2] = testing::testRobotKey(2, 99).publicKey();  // keys must differ; robot 2's slot is unused
  const Authenticator thief(testing::testKey(), testing::testMission(), forged, {{1, testing::testRobotKey(2)}});
  const Authenticator as_itself(testing::testKey(), testing::testMission(), testing::testRoster(),
                                {{2, testing::testRobotKey(2)}});

  // This robot (0) checks its receiver MAC: the thief's pairwise key with
  // robot 0 is not robot 1's. An observer (no pairwise keys) checks the
  // signature: not robot 1's either.
  TeamLink observer(testing::linkParams(-1, 3), auth);
  const auto both = [&](const std::vector<uint8_t>& bytes, const std::string& channel) {
    receive(bytes, channel);
    observer.onPacket(channel, bytes.data(), bytes.size(), 10);
  };
  both(testing::signedMeasurement(peerMeasurement(1, 0), thief), "UNIK_TEAM_MEAS");
  EXPECT_EQ(unauthenticated("bad_receiver_mac"), 1u);
  EXPECT_EQ(unauthenticated("bad_mac"), 0u) << "the thief holds the team key: the tag verifies";
  // Heartbeats and requests naming robot 1: refused the same way, not counted as robot 1's.
  both(testing::signedPacket(heartbeatOf(1, 1001, 1, 5), "UNIK_TEAM_HEARTBEAT", thief), "UNIK_TEAM_HEARTBEAT");
  both(testing::signedPacket(requestOf(1, 5, {{0, 1000, 0, 10}}, 1001, 1), "UNIK_TEAM_REQUEST", thief),
       "UNIK_TEAM_REQUEST");
  EXPECT_EQ(unauthenticated("bad_receiver_mac"), 3u);
  EXPECT_EQ(observer.stats().rejected_unauthenticated.at("bad_signature"), 3u);
  TeamMeasurement out;
  EXPECT_FALSE(link.popPeerMeasurement(&out)) << "nothing signed by the wrong robot reaches the estimator";
  const LinkStats s = link.stats();
  EXPECT_EQ(s.peers.at(1).received, 0u);
  EXPECT_EQ(s.peers.at(1).heartbeats, 0u);
  EXPECT_EQ(s.peers.at(1).requests, 0u);
  EXPECT_EQ(s.peers.at(1).rejected.size(), 0u) << "refused before decoding: nothing is charged to robot 1";
  // Robot 1's sequence 0 is not pre-claimed: the genuine one is accepted afterwards.
  receive(testing::signedMeasurement(peerMeasurement(1, 0), auth));
  ASSERT_TRUE(link.popPeerMeasurement(&out));
  EXPECT_EQ(out.measurement.agent_id, 1);
  // What the stolen key can still do: speak as robot 2 (until revoked, below).
  receive(testing::signedMeasurement(peerMeasurement(2, 0), as_itself));
  ASSERT_TRUE(link.popPeerMeasurement(&out));
  EXPECT_EQ(out.measurement.agent_id, 2);
  // The thief cannot ask its Authenticator to sign as a robot it holds no key of.
  EXPECT_THROW(testing::signedMeasurement(peerMeasurement(1, 1), as_itself), std::runtime_error);
}

// A lost robot is revoked: a roster without its key. Its packets, signed
// correctly with its own key, are refused as not_in_roster.
TEST(TeamLinkRoster, ARevokedRobotsPacketsAreRefusedAsNotInRoster) {
  Roster revoked = testing::testRoster();
  revoked.keys.erase(2);
  const Authenticator receiver_auth(testing::testKey(), testing::testMission(), revoked,
                                    {{0, testing::testRobotKey(0)}});
  const Authenticator lost(testing::testKey(), testing::testMission(), testing::testRoster(),
                           {{2, testing::testRobotKey(2)}});
  TeamLink link(testing::linkParams(0, 3), receiver_auth);
  const Scene scene;
  Rng rng(4);
  const auto bytes = testing::signedMeasurement(TeamMeasurement{scene.sense(2, 0, rng), 1002, 5}, lost);
  link.onPacket("UNIK_TEAM_MEAS", bytes.data(), bytes.size(), 10);
  EXPECT_EQ(link.stats().rejected_unauthenticated.at("not_in_roster"), 1u);
  TeamMeasurement out;
  EXPECT_FALSE(link.popPeerMeasurement(&out));
}

TEST(TeamLinkRoster, ALinkWithoutRosterOrOwnKeyIsRefused) {
  const Authenticator mac_only(testing::testKey(), testing::testMission());
  EXPECT_THROW(TeamLink(testing::linkParams(0, 2), mac_only), std::invalid_argument);
  const Authenticator other_robot(testing::testKey(), testing::testMission(), testing::testRoster(),
                                  {{1, testing::testRobotKey(1)}});
  try {
    TeamLink link(testing::linkParams(0, 2), other_robot);
    ADD_FAILURE() << "a link of robot 0 without robot 0's key";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no robot key of robot 0"), std::string::npos) << e.what();
  }
  // A key that is not the one the roster lists for its robot.
  EXPECT_THROW(Authenticator(testing::testKey(), testing::testMission(), testing::testRoster(),
                             {{0, testing::testRobotKey(1)}}),
               std::invalid_argument);
  EXPECT_THROW(Authenticator(testing::testKey(), testing::testMission(7), testing::testRoster(), {}),
               std::invalid_argument);
}

// A teammate (holding the team key) that changes a signed packet and re-tags
// it: the tag verifies, the signature does not. Without re-tagging: bad_mac.
// This robot checks its receiver MAC (it covers the signature too); an
// observer, without pairwise keys, the signature.
TEST_F(TeamLinkTest, ATamperedSignatureOrBodyIsRejectedAndCounted) {
  const auto good = testing::signedMeasurement(peerMeasurement(1, 0), auth);
  const TeamTrailer trailer = testing::trailerOf(good);
  const Authenticator mac_only(testing::testKey(), testing::testMission());
  TeamLink observer(testing::linkParams(-1, 3), auth);
  auto flipped_signature = good;
  flipped_signature[trailer.signature + 10] ^= 1;
  mac_only.sign("UNIK_TEAM_MEAS", flipped_signature.data(), flipped_signature.size());
  auto changed_y = good;
  changed_y[trailer.signature - 3] ^= 0x10;  // inside the last range
  mac_only.sign("UNIK_TEAM_MEAS", changed_y.data(), changed_y.size());
  for (const auto& bytes : {flipped_signature, changed_y}) {
    receive(bytes);
    observer.onPacket("UNIK_TEAM_MEAS", bytes.data(), bytes.size(), 10);
  }
  EXPECT_EQ(unauthenticated("bad_receiver_mac"), 2u);
  EXPECT_EQ(observer.stats().rejected_unauthenticated.at("bad_signature"), 2u);
  auto untagged = good;
  untagged[good.size() - kTagBytes - 1] ^= 1;
  receive(untagged);
  EXPECT_EQ(unauthenticated("bad_mac"), 1u);
  TeamMeasurement out;
  EXPECT_FALSE(link.popPeerMeasurement(&out));
  receive(good);
  EXPECT_TRUE(link.popPeerMeasurement(&out));
}

// Copies of a held measurement (re-offers, duplicates) are dropped after the
// tag, without the costly signature check: counted as duplicates, they
// change nothing (the held one is the genuine, verified one).
TEST_F(TeamLinkTest, ACopyOfAHeldMeasurementIsDroppedBeforeItsSignatureIsChecked) {
  const auto good = testing::signedMeasurement(peerMeasurement(1, 0), auth);
  receive(good);
  auto copy = good;
  copy[testing::trailerOf(good).signature + 10] ^= 1;  // a broken signature, re-tagged by a teammate
  Authenticator(testing::testKey(), testing::testMission()).sign("UNIK_TEAM_MEAS", copy.data(), copy.size());
  receive(copy);
  receive(good);
  EXPECT_EQ(link.stats().peers.at(1).duplicates, 2u);
  EXPECT_EQ(unauthenticated("bad_signature"), 0u);
  EXPECT_EQ(unauthenticated("bad_receiver_mac"), 0u);
  EXPECT_EQ(link.stats().verified_by_receiver_mac + link.stats().verified_by_signature, 1u) << "the original only";
  TeamMeasurement out;
  ASSERT_TRUE(link.popPeerMeasurement(&out));
  EXPECT_EQ(out.packet, good);
  EXPECT_FALSE(link.popPeerMeasurement(&out));
}

// Re-offers carry the original signer's bytes: robot 0 answers robot 2's
// request for robot 1's measurement with exactly the packet robot 1 signed,
// which verifies under robot 1's key alone.
TEST(TeamLinkRoster, ReoffersCarryTheOriginalSignersSignature) {
  const Scene scene;
  Rng rng(6);
  const Authenticator a0(testing::testKey(), testing::testMission(), testing::testRoster(), {{0, testing::testRobotKey(0)}});
  const Authenticator a1(testing::testKey(), testing::testMission(), testing::testRoster(), {{1, testing::testRobotKey(1)}});
  const Authenticator a2(testing::testKey(), testing::testMission(), testing::testRoster(), {{2, testing::testRobotKey(2)}});
  TeamLink r0(testing::linkParams(0, 3), a0), r1(testing::linkParams(1, 3), a1), r2(testing::linkParams(2, 3), a2);
  std::string error;
  TeamMeasurement sent;
  ASSERT_TRUE(r1.offerOwn(scene.sense(1, 0, rng), 5, &sent, &error)) << error;
  CollectingSink from1;
  r1.tick(1000000, from1);
  std::vector<uint8_t> original;
  for (const auto& [channel, bytes] : from1.packets) {
    r0.onPacket(channel, bytes.data(), bytes.size(), 1000000);  // robot 2 misses all of them
    if (channel == "UNIK_TEAM_MEAS") original = bytes;
  }
  ASSERT_FALSE(original.empty());
  TeamMeasurement got;
  ASSERT_TRUE(r0.popPeerMeasurement(&got));
  EXPECT_EQ(got.packet, original) << "the hand-off keeps the signed packet (for the durable log)";
  std::vector<uint8_t> reoffered;
  for (int64_t now = 2000000; now < 8000000 && reoffered.empty(); now += 1100000) {
    CollectingSink from0, from2;
    r0.tick(now, from0);
    for (const auto& [channel, bytes] : from0.packets) {
      if (channel == "UNIK_TEAM_MEAS") reoffered = bytes;
      r2.onPacket(channel, bytes.data(), bytes.size(), now);
    }
    r2.tick(now, from2);
    for (const auto& [channel, bytes] : from2.packets) r0.onPacket(channel, bytes.data(), bytes.size(), now);
  }
  EXPECT_EQ(reoffered, original);
  ASSERT_TRUE(r2.popPeerMeasurement(&got));
  EXPECT_EQ(got.measurement.agent_id, 1);
  EXPECT_TRUE(r2.stats().rejectedAll().empty());
  // Robot 1's entry for robot 2 travelled with the re-offer: robot 2 checked
  // it, never a signature (robot 0's heartbeats and requests too).
  EXPECT_GE(r2.stats().verified_by_receiver_mac, 2u);
  EXPECT_EQ(r2.stats().verified_by_signature, 0u);
}

// Pairwise keys: robot 2 (holding only its own keys, the team key and the
// roster) makes a packet that claims to be robot 1's, with a correct receiver
// MAC for itself (it shares k_12 with robot 1) and its best guess for robot 0
// (it lacks k_01). Robot 0 rejects it as bad_receiver_mac before anything is
// decoded or charged to robot 1; an observer, checking the signature, as
// bad_signature; only robot 2 itself is fooled.
TEST(TeamLinkPairwise, ATeammateCannotForgeAnotherRobotsPacketForAThirdRobot) {
  const Scene scene;
  Rng rng(8);
  const auto own = [](int robot) {
    return std::make_unique<Authenticator>(testing::testKey(), testing::testMission(), testing::testRoster(),
                                           std::map<int, RobotKey>{{robot, testing::testRobotKey(robot)}});
  };
  const auto a0 = own(0), a1 = own(1), a2 = own(2);
  const std::string channel = "UNIK_TEAM_MEAS";

  // Robot 2 builds "robot 1's" measurement: receivers as robot 1 lists them.
  unik_lcm::measurement_t msg;
  std::string error;
  ASSERT_TRUE(toLcm(TeamMeasurement{scene.sense(1, 0, rng), 1001, 5}, &msg, &error)) << error;
  std::copy(a2->mission().id.begin(), a2->mission().id.end(), std::begin(msg.mission_id));
  for (int r : a1->receiversOf(1)) msg.receivers.push_back({static_cast<int16_t>(r), {}});
  msg.num_receivers = static_cast<int16_t>(msg.receivers.size());
  ASSERT_EQ(msg.num_receivers, testing::kTestRosterRobots - 1);
  EXPECT_TRUE(a2->receiversOf(1).empty()) << "robot 2 cannot list receivers as robot 1";
  std::vector<uint8_t> forged(static_cast<size_t>(msg.getEncodedSize()));
  msg.encode(forged.data(), 0, static_cast<int>(forged.size()));
  const TeamTrailer trailer = testing::trailerOf(forged);
  uint8_t* entry_for_0 = forged.data() + trailer.receivers;  // receivers in id order: 0, 2, 3, ...
  uint8_t* entry_for_2 = entry_for_0 + kReceiverEntryBytes;
  ASSERT_EQ(readBigEndian(entry_for_2, 2), 2u);
  // A signature with its own key in robot 1's slot (it can make no other), then the MACs.
  std::vector<uint8_t> body(forged.begin(), forged.begin() + static_cast<long>(trailer.signature));
  testing::testRobotKey(2).sign(body.data(), body.size(), forged.data() + trailer.signature);
  ASSERT_TRUE(a2->receiverMac(channel, forged.data(), forged.size(), 1, 2, entry_for_2 + 2)) << "k_12 is robot 2's";
  EXPECT_FALSE(a2->receiverMac(channel, forged.data(), forged.size(), 1, 0, entry_for_0 + 2)) << "k_01 is not";
  // Its best guess for robot 0: the MAC under the key it does share with robot 0.
  ASSERT_TRUE(a2->receiverMac(channel, forged.data(), forged.size(), 2, 0, entry_for_0 + 2));
  Authenticator(testing::testKey(), testing::testMission()).sign(channel, forged.data(), forged.size());

  TeamLink r0(testing::linkParams(0, 3), *a0), r2(testing::linkParams(2, 3), *a2), observer(testing::linkParams(-1, 3), *a0);
  for (TeamLink* link : {&r0, &r2, &observer}) link->onPacket(channel, forged.data(), forged.size(), 10);
  TeamMeasurement out;
  EXPECT_FALSE(r0.popPeerMeasurement(&out)) << "robot 0 took robot 2's forgery as robot 1's";
  EXPECT_EQ(r0.stats().rejected_unauthenticated.at("bad_receiver_mac"), 1u);
  EXPECT_TRUE(r0.stats().peers.at(1).rejected.empty()) << "nothing is charged to robot 1";
  EXPECT_EQ(r0.stats().verified_by_signature, 0u) << "a wrong entry is never retried with the signature";
  EXPECT_FALSE(observer.popPeerMeasurement(&out));
  EXPECT_EQ(observer.stats().rejected_unauthenticated.at("bad_signature"), 1u);
  EXPECT_TRUE(r2.popPeerMeasurement(&out)) << "robot 2 fools only itself";

  // Robot 1's genuine packet: robot 0 checks its entry, the observer the signature.
  const auto genuine = testing::signedMeasurement(TeamMeasurement{scene.sense(1, 0, rng), 1001, 5}, *a1);
  for (TeamLink* link : {&r0, &observer}) link->onPacket(channel, genuine.data(), genuine.size(), 20);
  EXPECT_TRUE(r0.popPeerMeasurement(&out));
  EXPECT_EQ(r0.stats().verified_by_receiver_mac, 1u);
  EXPECT_TRUE(observer.popPeerMeasurement(&out));
  EXPECT_EQ(observer.stats().verified_by_signature, 1u);
  EXPECT_EQ(observer.stats().verified_by_receiver_mac, 0u);
}

// A packet without an entry for this robot (its sender's roster does not list
// it, e.g. while a new roster is handed out) is checked by its signature.
TEST(TeamLinkPairwise, APacketWithoutThisRobotsEntryIsCheckedByItsSignature) {
  const Scene scene;
  Rng rng(9);
  Roster without_0 = testing::testRoster();
  without_0.keys.erase(0);
  const Authenticator a1(testing::testKey(), testing::testMission(), without_0, {{1, testing::testRobotKey(1)}});
  const Authenticator a0(testing::testKey(), testing::testMission(), testing::testRoster(), {{0, testing::testRobotKey(0)}});
  const auto bytes = testing::signedMeasurement(TeamMeasurement{scene.sense(1, 0, rng), 1001, 5}, a1);
  EXPECT_EQ(testing::trailerOf(bytes).count, testing::kTestRosterRobots - 2);
  TeamLink r0(testing::linkParams(0, 3), a0);
  r0.onPacket("UNIK_TEAM_MEAS", bytes.data(), bytes.size(), 10);
  TeamMeasurement out;
  EXPECT_TRUE(r0.popPeerMeasurement(&out));
  EXPECT_EQ(r0.stats().verified_by_signature, 1u);
  EXPECT_EQ(r0.stats().verified_by_receiver_mac, 0u);
}

// Receiver MACs take the room of heartbeat sources: with 7 teammates' MACs
// a heartbeat lists at most 64 - 7 sources and stays one datagram (1,345
// bytes at most), whatever it holds.
TEST_F(TeamLinkTest, AHeartbeatListsOneSourceFewerPerReceiverMac) {
  for (int epoch = 1; epoch <= 40; ++epoch) {
    for (int robot : {1, 2}) receive(testing::signedMeasurement(TeamMeasurement{scene.sense(robot, 0, rng), epoch, 5}, auth));
  }
  ASSERT_EQ(link.sources().size(), 80u);
  CollectingSink sink;
  link.tick(100, sink);
  ASSERT_EQ(sink.packets.size(), 1u);
  const auto& bytes = sink.packets[0].second;
  unik_lcm::heartbeat_t hb;
  ASSERT_EQ(hb.decode(bytes.data(), 0, static_cast<int>(bytes.size())), static_cast<int>(bytes.size()));
  EXPECT_EQ(hb.num_receivers, testing::kTestRosterRobots - 1);
  EXPECT_EQ(hb.num_sources, unik_lcm::heartbeat_t::MAX_SOURCES - (testing::kTestRosterRobots - 1));
  EXPECT_LE(bytes.size(), 1345u);
}

// An observer (the ground station) with its key in the roster: robots add a
// receiver MAC for it (receiver id -1), and it checks that entry instead of
// the signature, for measurements and heartbeats alike. Without its key, or
// for a packet whose sender's roster does not list it, the signature.
TEST(TeamLinkObserver, AnObserverWithItsKeyChecksItsReceiverMac) {
  const Scene scene;
  Rng rng(10);
  const Roster roster = testing::testRosterWithObserver();
  const Authenticator a1(testing::testKey(), testing::testMission(), roster, {{1, testing::testRobotKey(1)}});
  EXPECT_EQ(a1.receiversOf(1).front(), observerReceiverId(1)) << "observers first, in id order";
  EXPECT_EQ(a1.receiversOf(1).size(), static_cast<size_t>(testing::kTestRosterRobots));
  const RobotKey observer_key = testing::testObserverKey();
  const Authenticator with_key(testing::testKey(), testing::testMission(), roster, {}, &observer_key);
  const Authenticator without_key(testing::testKey(), testing::testMission(), roster, {});
  EXPECT_EQ(with_key.observerId(), -1);
  EXPECT_FALSE(with_key.canSignAs(-1)) << "an observer signs nothing";
  TeamLink keyed(testing::linkParams(-1, 3), with_key), plain(testing::linkParams(-1, 3), without_key);

  const auto measurement = testing::signedMeasurement(TeamMeasurement{scene.sense(1, 0, rng), 1001, 5}, a1);
  const auto heartbeat = testing::signedPacket(testing::heartbeatOf(1, 1001, 0, 5), "UNIK_TEAM_HEARTBEAT", a1);
  for (TeamLink* link : {&keyed, &plain}) {
    link->onPacket("UNIK_TEAM_MEAS", measurement.data(), measurement.size(), 10);
    link->onPacket("UNIK_TEAM_HEARTBEAT", heartbeat.data(), heartbeat.size(), 10);
    TeamMeasurement out;
    EXPECT_TRUE(link->popPeerMeasurement(&out));
    EXPECT_EQ(link->stats().peers.at(1).heartbeats, 1u);
  }
  EXPECT_EQ(keyed.stats().verified_by_receiver_mac, 2u);
  EXPECT_EQ(keyed.stats().verified_by_signature, 0u);
  EXPECT_EQ(plain.stats().verified_by_signature, 2u);
  EXPECT_EQ(plain.stats().verified_by_receiver_mac, 0u);

  // Robot 2 still on the old roster (no observer): no entry, so the signature.
  const Authenticator a2_old(testing::testKey(), testing::testMission(), testing::testRoster(),
                             {{2, testing::testRobotKey(2)}});
  const auto old = testing::signedMeasurement(TeamMeasurement{scene.sense(2, 0, rng), 1002, 5}, a2_old);
  keyed.onPacket("UNIK_TEAM_MEAS", old.data(), old.size(), 20);
  TeamMeasurement out;
  EXPECT_TRUE(keyed.popPeerMeasurement(&out));
  EXPECT_EQ(keyed.stats().verified_by_signature, 1u);

  // A damaged observer entry is refused, never retried with the signature.
  auto damaged = testing::signedMeasurement(TeamMeasurement{scene.sense(1, 1, rng), 1001, 5}, a1);
  damaged[testing::trailerOf(damaged).receivers + 2] ^= 1;  // the first entry: the observer's
  Authenticator(testing::testKey(), testing::testMission()).sign("UNIK_TEAM_MEAS", damaged.data(), damaged.size());
  keyed.onPacket("UNIK_TEAM_MEAS", damaged.data(), damaged.size(), 30);
  EXPECT_FALSE(keyed.popPeerMeasurement(&out));
  EXPECT_EQ(keyed.stats().rejected_unauthenticated.at("bad_receiver_mac"), 1u);
  EXPECT_EQ(keyed.stats().verified_by_signature, 1u);
  // Robot 0's entry renamed to the observer's: two entries for -1, counted as malformed.
  auto twice = testing::signedMeasurement(TeamMeasurement{scene.sense(1, 2, rng), 1001, 5}, a1);
  uint8_t* second = twice.data() + testing::trailerOf(twice).receivers + kReceiverEntryBytes;
  ASSERT_EQ(readBigEndian(second, 2), 0u);
  second[0] = second[1] = 0xff;
  Authenticator(testing::testKey(), testing::testMission()).sign("UNIK_TEAM_MEAS", twice.data(), twice.size());
  keyed.onPacket("UNIK_TEAM_MEAS", twice.data(), twice.size(), 40);
  EXPECT_FALSE(keyed.popPeerMeasurement(&out));
  EXPECT_EQ(keyed.stats().rejected_unauthenticated.at("bad_receivers"), 1u);
}

// Robot 2 (its own key, the team key, the roster) forges "robot 1's" packet
// for the observer: k_{1,obs} comes from X25519 of robot 1's and the
// observer's keys, so robot 2's best guess (its own k_{2,obs}) fails; the
// observer refuses it as bad_receiver_mac, with no signature fallback.
TEST(TeamLinkObserver, ARobotCannotForgeAnotherRobotsPacketForTheObserver) {
  const Scene scene;
  Rng rng(11);
  const Roster roster = testing::testRosterWithObserver();
  const Authenticator a1(testing::testKey(), testing::testMission(), roster, {{1, testing::testRobotKey(1)}});
  const Authenticator a2(testing::testKey(), testing::testMission(), roster, {{2, testing::testRobotKey(2)}});
  const RobotKey observer_key = testing::testObserverKey();
  const Authenticator obs(testing::testKey(), testing::testMission(), roster, {}, &observer_key);
  const std::string channel = "UNIK_TEAM_MEAS";

  unik_lcm::measurement_t msg;
  std::string error;
  ASSERT_TRUE(toLcm(TeamMeasurement{scene.sense(1, 0, rng), 1001, 5}, &msg, &error)) << error;
  std::copy(a2.mission().id.begin(), a2.mission().id.end(), std::begin(msg.mission_id));
  for (int r : a1.receiversOf(1)) msg.receivers.push_back({static_cast<int16_t>(r), {}});
  msg.num_receivers = static_cast<int16_t>(msg.receivers.size());
  std::vector<uint8_t> forged(static_cast<size_t>(msg.getEncodedSize()));
  msg.encode(forged.data(), 0, static_cast<int>(forged.size()));
  const TeamTrailer trailer = testing::trailerOf(forged);
  uint8_t* entry_for_observer = forged.data() + trailer.receivers;  // id -1 comes first
  ASSERT_EQ(static_cast<int16_t>(readBigEndian(entry_for_observer, 2)), -1);
  std::vector<uint8_t> body(forged.begin(), forged.begin() + static_cast<long>(trailer.signature));
  testing::testRobotKey(2).sign(body.data(), body.size(), forged.data() + trailer.signature);
  EXPECT_FALSE(a2.receiverMac(channel, forged.data(), forged.size(), 1, -1, entry_for_observer + 2))
      << "robot 2 holds no k_{1,obs}";
  ASSERT_TRUE(a2.receiverMac(channel, forged.data(), forged.size(), 2, -1, entry_for_observer + 2));
  Authenticator(testing::testKey(), testing::testMission()).sign(channel, forged.data(), forged.size());

  TeamLink observer(testing::linkParams(-1, 3), obs);
  observer.onPacket(channel, forged.data(), forged.size(), 10);
  TeamMeasurement out;
  EXPECT_FALSE(observer.popPeerMeasurement(&out)) << "the observer took robot 2's forgery as robot 1's";
  EXPECT_EQ(observer.stats().rejected_unauthenticated.at("bad_receiver_mac"), 1u);
  EXPECT_EQ(observer.stats().verified_by_signature, 0u) << "a wrong entry is never retried with the signature";
  EXPECT_TRUE(observer.stats().peers.at(1).rejected.empty()) << "nothing is charged to robot 1";
  // The genuine one passes by the observer's entry.
  const auto genuine = testing::signedMeasurement(TeamMeasurement{scene.sense(1, 0, rng), 1001, 5}, a1);
  observer.onPacket(channel, genuine.data(), genuine.size(), 20);
  EXPECT_TRUE(observer.popPeerMeasurement(&out));
  EXPECT_EQ(observer.stats().verified_by_receiver_mac, 1u);
}

// The observer shares a pairwise key with every robot, but it is no sender:
// a measurement, heartbeat or request naming the observer's id (-1) with a
// correct receiver MAC for robot 0 is refused as not_in_roster (nothing
// handed on, no re-offer); its entry for robot 0 in a packet naming robot 1
// fails (it lacks k_01); it cannot sign at all.
TEST(TeamLinkObserver, AnObserverCannotActAsARobot) {
  const Scene scene;
  Rng rng(12);
  const Roster roster = testing::testRosterWithObserver();
  const RobotKey observer_key = testing::testObserverKey();
  const Authenticator obs(testing::testKey(), testing::testMission(), roster, {}, &observer_key);
  const Authenticator a0(testing::testKey(), testing::testMission(), roster, {{0, testing::testRobotKey(0)}});
  const Authenticator a1(testing::testKey(), testing::testMission(), roster, {{1, testing::testRobotKey(1)}});
  EXPECT_TRUE(obs.receiversOf(-1).empty());
  EXPECT_THROW(testing::signedPacket(testing::heartbeatOf(-1, 1001, 0, 5), "UNIK_TEAM_HEARTBEAT", obs),
               std::invalid_argument);
  TeamLink r0(testing::linkParams(0, 3), a0);
  // Robot 0 holds a measurement of robot 1: a request for it would cause a re-offer.
  const auto held = testing::signedMeasurement(TeamMeasurement{scene.sense(1, 0, rng), 1001, 5}, a1);
  r0.onPacket("UNIK_TEAM_MEAS", held.data(), held.size(), 1);
  TeamMeasurement out;
  ASSERT_TRUE(r0.popPeerMeasurement(&out));

  // Hand-made packets as `sender`, with an entry for robot 0 made with the
  // observer's k_{obs,0} (or, naming robot 1, its best guess), then tagged.
  const auto asObserver = [&](auto msg, const std::string& channel, int sender) {
    std::copy(obs.mission().id.begin(), obs.mission().id.end(), std::begin(msg.mission_id));
    msg.robot_id = static_cast<int16_t>(sender);
    msg.receivers = {{0, {}}};
    msg.num_receivers = 1;
    std::vector<uint8_t> bytes(static_cast<size_t>(msg.getEncodedSize()));
    msg.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
    const TeamTrailer trailer = testing::trailerOf(bytes);
    EXPECT_TRUE(obs.receiverMac(channel, bytes.data(), bytes.size(), -1, 0, bytes.data() + trailer.receivers + 2));
    obs.sign(channel, bytes.data(), bytes.size());
    return bytes;
  };
  unik_lcm::measurement_t meas;
  std::string error;
  ASSERT_TRUE(toLcm(TeamMeasurement{scene.sense(0, 0, rng), 1001, 5}, &meas, &error)) << error;
  meas.sequence = 7;
  const auto m = asObserver(meas, "UNIK_TEAM_MEAS", -1);
  const auto hb = asObserver(testing::heartbeatOf(0, 1001, 0, 5), "UNIK_TEAM_HEARTBEAT", -1);
  const auto req = asObserver(testing::requestOf(0, 5, {{1, 1001, 0, 1}}), "UNIK_TEAM_REQUEST", -1);
  const auto as_robot_1 = asObserver(testing::heartbeatOf(0, 1001, 1, 5), "UNIK_TEAM_HEARTBEAT", 1);
  r0.onPacket("UNIK_TEAM_MEAS", m.data(), m.size(), 10);
  r0.onPacket("UNIK_TEAM_HEARTBEAT", hb.data(), hb.size(), 10);
  r0.onPacket("UNIK_TEAM_REQUEST", req.data(), req.size(), 10);
  r0.onPacket("UNIK_TEAM_HEARTBEAT", as_robot_1.data(), as_robot_1.size(), 10);
  EXPECT_FALSE(r0.popPeerMeasurement(&out));
  const LinkStats s = r0.stats();
  EXPECT_EQ(s.rejected_unauthenticated.at("not_in_roster"), 3u);
  EXPECT_EQ(s.rejected_unauthenticated.at("bad_receiver_mac"), 1u);
  EXPECT_EQ(s.verified_by_receiver_mac, 1u) << "only robot 1's genuine measurement";
  EXPECT_EQ(s.peers.at(1).heartbeats, 0u);
  CollectingSink sink;
  r0.tick(2000000, sink);
  for (const auto& [channel, bytes] : sink.packets) EXPECT_NE(channel, "UNIK_TEAM_MEAS") << "a re-offer was caused";
  // An observer key in a robot's link is refused.
  EXPECT_THROW(TeamLink(testing::linkParams(0, 3),
                        Authenticator(testing::testKey(), testing::testMission(), roster,
                                      {{0, testing::testRobotKey(0)}}, &observer_key)),
               std::invalid_argument);
}


// ---- Issue 19: what one insider may cost the others ----

// Delivers every packet `from` published to each of `to` at now_us.
void deliverAll(const CollectingSink& from, const std::vector<TeamLink*>& to, int64_t now_us) {
  for (const auto& [channel, bytes] : from.packets) {
    for (TeamLink* link : to) link->onPacket(channel, bytes.data(), bytes.size(), now_us);
  }
}

// Finding 2: two heartbeats of robot 2 (an insider) listing 60 invented
// epochs of robot 0 each. Robot 1 keeps robot 0's real source (a robot's
// epochs are adopted from its own signed packets only; a teammate's listing
// never evicts one) and requests none of them; a late robot 3, after robot
// 0 left, still gets all 300 of robot 0's measurements from robot 1.
TEST(TeamLinkInsider, InventedEpochsOfAnotherRobotEvictNothingAndAreNeverRequested) {
  const Scene scene;
  Rng rng(5);
  const Authenticator auth(testing::testKey(), testing::testMission(), testing::testRoster(), testing::testRobotKeys());
  TeamLink holder(testing::linkParams(1, 4), auth);
  const int64_t epoch0 = 1000;
  TeamMeasurement out;
  for (uint64_t seq = 0; seq < 300; ++seq) {
    const auto bytes = testing::signedMeasurement(TeamMeasurement{scene.sense(0, seq, rng), epoch0, 1000}, auth);
    holder.onPacket("UNIK_TEAM_MEAS", bytes.data(), bytes.size(), 1000);
    ASSERT_TRUE(holder.popPeerMeasurement(&out));
  }
  for (int64_t k = 0; k < 2; ++k) {
    std::vector<unik_lcm::source_count_t> invented;
    for (int i = 0; i < 60; ++i) invented.push_back({0, 5000 + 60 * k + i, 0, 10});
    const int64_t t = 2000000 + k * 1000000;
    const auto bytes = testing::signedPacket(heartbeatOf(2, 1002, k, t, invented), "UNIK_TEAM_HEARTBEAT", auth);
    holder.onPacket("UNIK_TEAM_HEARTBEAT", bytes.data(), bytes.size(), t);
  }
  ASSERT_EQ(holder.stats().peers.at(2).heartbeats, 2u) << "the insider's heartbeats are accepted";
  TeamLink late(testing::linkParams(3, 4), auth);
  std::set<uint64_t> got;
  size_t phantom_ranges = 0, ranges = 0;
  int64_t done_us = -1;
  for (int64_t t = 4000000; t < 60000000 && (done_us < 0 || t < done_us + 5000000); t += 10000) {
    CollectingSink from_holder, from_late;
    holder.tick(t, from_holder);
    deliverAll(from_holder, {&late}, t);
    late.tick(t, from_late);
    deliverAll(from_late, {&holder}, t);
    for (const CollectingSink* sink : {&from_holder, &from_late}) {
      for (const auto& [robot, epoch, first, count] : requestedRanges(*sink)) {
        ++ranges;
        phantom_ranges += robot == 0 && epoch != epoch0;
      }
    }
    while (late.popPeerMeasurement(&out)) {
      EXPECT_EQ(out.measurement.agent_id, 0);
      EXPECT_EQ(out.boot_epoch, epoch0);
      got.insert(out.measurement.sequence);
    }
    if (got.size() == 300 && done_us < 0) done_us = t;
  }
  EXPECT_EQ(got.size(), 300u);
  EXPECT_GT(ranges, 0u);
  EXPECT_EQ(phantom_ranges, 0u);
  EXPECT_EQ(holder.stats().epochs_evicted, 0u);
  for (const auto& source : holder.sources()) EXPECT_EQ(source.boot_epoch, epoch0) << "robot " << source.robot_id;
}

// One team of 4 for the flooding runs: robot 0 took 4,596 measurements
// (then left); robot 1 holds them all, robot 2 lacks the last 500 (a real
// gap), robot 3 (an insider) holds them all too.
struct FloodRun {
  double seconds = -1.0;  // [s] until robot 2 held all 4,596 (-1: not within 120 s)
  int64_t gap_filled = 0;
  uint64_t requested_held = 0;  // robot 3's ranges refused by robot 1
  uint64_t reoffers_sent = 0;   // by robot 1
  uint64_t budget_bytes = 0;    // [bytes] robot 1 sent of its re-offer budget
};

const std::vector<std::vector<uint8_t>>& robotZeroPackets(const Authenticator& auth) {
  static const std::vector<std::vector<uint8_t>> packets = [&] {
    const Scene scene;
    Rng rng(8);
    std::vector<std::vector<uint8_t>> out;
    for (uint64_t seq = 0; seq < 4596; ++seq) {
      out.push_back(testing::signedMeasurement(TeamMeasurement{scene.sense(0, seq, rng), 1000, 1000}, auth));
    }
    return out;
  }();
  return packets;
}

// attacker: robot 3 asks robot 1 ten times a second for the first 4,096
// measurements of robot 0 (which it holds); announces: its heartbeats
// (once a second) say it holds them. Simulated time, 10 ms steps.
FloodRun fillGapOf500(bool attacker, bool announces) {
  const Authenticator auth(testing::testKey(), testing::testMission(), testing::testRoster(), testing::testRobotKeys());
  const auto& packets = robotZeroPackets(auth);
  TeamLink holder(testing::linkParams(1, 4), auth), honest(testing::linkParams(2, 4), auth);
  std::string error;
  for (size_t i = 0; i < packets.size(); ++i) {
    if (!holder.restore(packets[i], &error)) throw std::runtime_error(error);
    if (i < 4096 && !honest.restore(packets[i], &error)) throw std::runtime_error(error);
  }
  FloodRun run;
  int64_t counter = 0;
  const int64_t start = 1000000;
  for (int64_t t = start; t < start + 120000000; t += 10000) {
    if (attacker && (t - start) % 100000 == 0) {
      const auto request = testing::signedPacket(requestOf(3, t, {{0, 1000, 0, 4096}}, 1003, counter++),
                                                 "UNIK_TEAM_REQUEST", auth);
      holder.onPacket("UNIK_TEAM_REQUEST", request.data(), request.size(), t);
    }
    if (attacker && announces && (t - start) % 1000000 == 0) {
      const auto heartbeat = testing::signedPacket(heartbeatOf(3, 1003, (t - start) / 1000000, t, {{0, 1000, 4596, 4596}}),
                                                   "UNIK_TEAM_HEARTBEAT", auth);
      holder.onPacket("UNIK_TEAM_HEARTBEAT", heartbeat.data(), heartbeat.size(), t);
    }
    CollectingSink from_holder, from_honest;
    holder.tick(t, from_holder);
    deliverAll(from_holder, {&honest}, t);
    honest.tick(t, from_honest);
    deliverAll(from_honest, {&holder}, t);
    TeamMeasurement out;
    while (honest.popPeerMeasurement(&out)) ++run.gap_filled;
    if (run.gap_filled == 500) {
      run.seconds = 1e-6 * static_cast<double>(t - start);
      break;
    }
  }
  const Counts& rejected = holder.stats().peers.at(3).rejected;
  run.requested_held = rejected.count("requested_held") ? rejected.at("requested_held") : 0;
  run.reoffers_sent = holder.stats().reoffers_sent;
  run.budget_bytes = holder.stats().budget_bytes_sent;
  return run;
}

// Finding 2: ten requests a second for 4,096 measurements everyone holds do
// not delay a real gap of 500: the requester's heartbeat said it holds
// them, so its requests are refused (and counted); robot 1 serves
// requesters in turn, so even one that lies about what it holds takes at
// most half of robot 1's re-offer budget.
TEST(TeamLinkInsider, AFloodingRequesterDoesNotStarveARealGap) {
  const FloodRun alone = fillGapOf500(false, false);
  ASSERT_GT(alone.seconds, 0.0);
  EXPECT_EQ(alone.gap_filled, 500);
  const FloodRun flooded = fillGapOf500(true, true);
  EXPECT_EQ(flooded.gap_filled, 500);
  EXPECT_GT(flooded.seconds, 0.0);
  EXPECT_LE(flooded.seconds, 1.2 * alone.seconds) << "without the attacker: " << alone.seconds << " s";
  EXPECT_GE(flooded.requested_held, static_cast<uint64_t>(10 * flooded.seconds) - 10);
  // A requester whose heartbeats do not say what it holds is served in
  // turn with robot 2: one re-offer each, after the first second's burst
  // (its request came first) — about twice the time (measured 11.9 s vs 5.0 s).
  const FloodRun lying = fillGapOf500(true, false);
  EXPECT_EQ(lying.gap_filled, 500);
  EXPECT_GT(lying.seconds, 0.0);
  EXPECT_EQ(lying.requested_held, 0u);
  const double packet_bytes = static_cast<double>(alone.budget_bytes) / static_cast<double>(alone.reoffers_sent);
  const double burst = TeamLinkParams().budget_bytes_per_s / packet_bytes;
  EXPECT_LE(static_cast<double>(lying.reoffers_sent - 500), 500 + burst + 1)
      << "robot 3 got more than its turns";
  RecordProperty("seconds_alone", std::to_string(alone.seconds));
  RecordProperty("seconds_flooded", std::to_string(flooded.seconds));
  RecordProperty("seconds_lying_flooder", std::to_string(lying.seconds));
  RecordProperty("reoffers", std::to_string(alone.reoffers_sent) + " " + std::to_string(flooded.reoffers_sent) + " " +
                                 std::to_string(lying.reoffers_sent));
  RecordProperty("bytes", std::to_string(alone.budget_bytes) + " " + std::to_string(flooded.budget_bytes) + " " +
                              std::to_string(lying.budget_bytes));
}

// Finding 3: robot 1's counter file is lost, so its next boot's epoch
// ((1 << 24) | nonce) is below the last one's ((7 << 24) | nonce). Robot 0
// accepts its heartbeats and requests (its own key signed them, sent after
// everything before), so it catches up the 5 measurements robot 0 took
// while it was down; replays of either boot's packets are still refused.
TEST(TeamLinkEpochs, ARobotThatLostItsCounterFileIsAcceptedAndCatchesUp) {
  const Scene scene;
  Rng rng(4);
  const Authenticator auth(testing::testKey(), testing::testMission(), testing::testRoster(), testing::testRobotKeys());
  TeamLink holder(testing::linkParams(0, 2), auth);
  TeamLinkParams first_boot = testing::linkParams(1, 2);
  first_boot.boot_epoch = (int64_t{7} << 24) | 0x1234;
  TeamLink before(first_boot, auth);
  CollectingSink old_heartbeat;
  before.tick(1000000, old_heartbeat);
  deliverAll(old_heartbeat, {&holder}, 1000000);
  const auto old_request = testing::signedPacket(requestOf(1, 1500000, {{0, 1000, 0, 1}}, first_boot.boot_epoch, 0),
                                                 "UNIK_TEAM_REQUEST", auth);
  holder.onPacket("UNIK_TEAM_REQUEST", old_request.data(), old_request.size(), 1500000);
  ASSERT_EQ(holder.stats().peers.at(1).heartbeats, 1u);
  ASSERT_EQ(holder.stats().peers.at(1).requests, 1u);
  std::string error;
  CollectingSink lost;  // robot 1 is down: nobody hears these
  for (uint64_t seq = 0; seq < 5; ++seq) {
    ASSERT_TRUE(holder.offerOwn(scene.sense(0, seq, rng), 2000000, nullptr, &error)) << error;
  }
  holder.tick(2000000, lost);
  TeamLinkParams second_boot = first_boot;
  second_boot.boot_epoch = (int64_t{1} << 24) | 0x777;
  TeamLink after(second_boot, auth);
  std::set<uint64_t> got;
  CollectingSink new_heartbeats;
  for (int64_t t = 5000000; t < 30000000 && got.size() < 5; t += 10000) {
    CollectingSink from_holder, from_after;
    holder.tick(t, from_holder);
    deliverAll(from_holder, {&after}, t);
    after.tick(t, from_after);
    deliverAll(from_after, {&holder}, t);
    for (const auto& packet : from_after.packets) {
      if (packet.first == "UNIK_TEAM_HEARTBEAT") new_heartbeats.packets.push_back(packet);
    }
    TeamMeasurement out;
    while (after.popPeerMeasurement(&out)) got.insert(out.measurement.sequence);
  }
  EXPECT_EQ(got, (std::set<uint64_t>{0, 1, 2, 3, 4}));
  LinkStats s = holder.stats();
  EXPECT_EQ(s.peers.at(1).rejected.count("replayed"), 0u);
  EXPECT_GE(s.peers.at(1).heartbeats, 2u);
  EXPECT_GE(s.peers.at(1).requests, 2u);
  // Replays: the first boot's heartbeat and request, and the new boot's first heartbeat.
  ASSERT_FALSE(new_heartbeats.packets.empty());
  deliverAll(old_heartbeat, {&holder}, 31000000);
  holder.onPacket("UNIK_TEAM_REQUEST", old_request.data(), old_request.size(), 31000000);
  const auto& replay = new_heartbeats.packets.front().second;
  holder.onPacket("UNIK_TEAM_HEARTBEAT", replay.data(), replay.size(), 31000000);
  s = holder.stats();
  EXPECT_EQ(s.peers.at(1).rejected.at("replayed"), 3u);
}

// Finding 5: packets without this robot's entry from a robot that shares a
// pairwise key with it (honest packets always carry it) are checked by
// their Ed25519 signature only within a per-sender budget (20 a second,
// bursts of 20): beyond, dropped before verification and counted. The
// clock is the receive time onPacket is given.
TEST(TeamLinkPairwise, PacketsWithoutThisRobotsEntryAreSignatureCheckedOnlyWithinTheSendersBudget) {
  const Scene scene;
  Rng rng(9);
  Roster without_0 = testing::testRoster();
  without_0.keys.erase(0);
  const Authenticator a1(testing::testKey(), testing::testMission(), without_0,
                         {{1, testing::testRobotKey(1)}, {2, testing::testRobotKey(2)}});
  const Authenticator full(testing::testKey(), testing::testMission(), testing::testRoster(), testing::testRobotKeys());
  TeamLink r0(testing::linkParams(0, 3), full);
  const TeamLinkParams defaults;
  ASSERT_EQ(defaults.signature_checks_per_s, 20.0);
  ASSERT_EQ(defaults.signature_burst, 20.0);
  uint64_t seq = 0;
  auto noEntry = [&](int robot, bool forged_signature) {
    auto bytes = testing::signedMeasurement(TeamMeasurement{scene.sense(robot, seq++, rng), 1001, 5}, a1);
    if (forged_signature) {
      bytes[testing::trailerOf(bytes).signature] ^= 1;
      a1.sign("UNIK_TEAM_MEAS", bytes.data(), bytes.size());  // an insider re-tags it
    }
    return bytes;
  };
  auto count = [&](const char* reason) {
    const Counts& c = r0.stats().rejected_unauthenticated;
    return c.count(reason) ? c.at(reason) : 0;
  };
  // 100 forged ones at one instant: 20 checked (bad_signature), 80 never.
  for (int i = 0; i < 100; ++i) {
    const auto bytes = noEntry(1, true);
    r0.onPacket("UNIK_TEAM_MEAS", bytes.data(), bytes.size(), 1000000);
  }
  EXPECT_EQ(count("bad_signature"), 20u);
  EXPECT_EQ(count("signature_rate_limited"), 80u);
  // The same sender's packets with the entry are unaffected; another sender has its own budget.
  const auto with_entry = testing::signedMeasurement(TeamMeasurement{scene.sense(1, seq++, rng), 1001, 5}, full);
  r0.onPacket("UNIK_TEAM_MEAS", with_entry.data(), with_entry.size(), 1000000);
  const auto of_2 = noEntry(2, false);
  r0.onPacket("UNIK_TEAM_MEAS", of_2.data(), of_2.size(), 1000000);
  EXPECT_EQ(r0.stats().verified_by_receiver_mac, 1u);
  EXPECT_EQ(r0.stats().verified_by_signature, 1u);
  // 0.5 s later robot 1 has 10 checks again: 10 of 20 genuine ones pass.
  for (int i = 0; i < 20; ++i) {
    const auto bytes = noEntry(1, false);
    r0.onPacket("UNIK_TEAM_MEAS", bytes.data(), bytes.size(), 1500000);
  }
  EXPECT_EQ(r0.stats().verified_by_signature, 11u);
  EXPECT_EQ(count("signature_rate_limited"), 90u);
  TeamMeasurement out;
  int handed = 0;
  while (r0.popPeerMeasurement(&out)) ++handed;
  EXPECT_EQ(handed, 12);
  // An observer asks for nothing again, so it checks every one (its roster
  // lists it; robot 1's, an older one, does not).
  const RobotKey observer_key = testing::testObserverKey();
  const Authenticator station(testing::testKey(), testing::testMission(), testing::testRosterWithObserver(), {},
                              &observer_key);
  TeamLink observer(testing::linkParams(-1, 3), station);
  for (int i = 0; i < 30; ++i) {
    const auto bytes = noEntry(1, false);
    observer.onPacket("UNIK_TEAM_MEAS", bytes.data(), bytes.size(), 1000000);
  }
  EXPECT_EQ(observer.stats().verified_by_signature, 30u);
  EXPECT_TRUE(observer.stats().rejectedAll().empty());
}

}  // namespace
}  // namespace unik::team
