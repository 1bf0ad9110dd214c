// Measurement visibility on the wire (measurement_t version 4, issue 21):
// it round-trips bit for bit, fully seen travels as none, version 3 packets
// are old_format, a bad visibility in a signed packet is a counted refusal
// with nothing handed on, and durable logs keep it so a rebuilt belief is
// the robot's.
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>

#include <gtest/gtest.h>

#include <unik_lcm/measurement_t.hpp>

#include "lcm_test_util.hpp"
#include "unik_search/core/search_method.hpp"
#include "unik_search/lcm/conversions.hpp"
#include "unik_search/lcm/durable_log.hpp"
#include "unik_search/lcm/packet.hpp"

namespace unik::team {
namespace {

// A measurement of robot `robot` whose rows were seen 1, 0, 0.3, 0.1 + 0.2, ... in turn.
TeamMeasurement occluded(const testing::Scene& scene, int robot, uint64_t sequence, Rng& rng) {
  TeamMeasurement tm{scene.sense(robot, sequence, rng), 1000 + robot, 5};
  const double shares[] = {1.0, 0.0, 0.3, 0.1 + 0.2};  // 0.1 + 0.2: not representable in float
  for (size_t q = 0; q < tm.measurement.cells.size(); ++q) tm.measurement.visibility.push_back(shares[q % 4]);
  return tm;
}

TEST(VisibilityWire, RoundTripsBitExactAndFullySeenTravelsAsNone) {
  const testing::Scene scene;
  Rng rng(5);
  const TeamMeasurement in = occluded(scene, 2, 41, rng);
  unik_lcm::measurement_t msg;
  std::string error;
  ASSERT_TRUE(toLcm(in, &msg, &error)) << error;
  EXPECT_EQ(msg.version, 4);
  EXPECT_EQ(static_cast<size_t>(msg.num_visibility), in.measurement.cells.size());
  EXPECT_EQ(static_cast<size_t>(msg.getEncodedSize()),
            measurementPacketSize(static_cast<int>(in.measurement.cells.size()), 0, true));
  TeamMeasurement out;
  ASSERT_TRUE(fromLcm(msg, &out, &error)) << error;
  ASSERT_EQ(out.measurement.visibility.size(), in.measurement.visibility.size());
  for (size_t q = 0; q < in.measurement.visibility.size(); ++q) {
    EXPECT_EQ(std::memcmp(&out.measurement.visibility[q], &in.measurement.visibility[q], sizeof(double)), 0);
  }
  // None, or every row 1: no visibility on the wire, back as none (fully seen).
  for (const bool all_ones : {false, true}) {
    TeamMeasurement seen = in;
    seen.measurement.visibility.assign(all_ones ? seen.measurement.cells.size() : 0, 1.0);
    ASSERT_TRUE(toLcm(seen, &msg, &error)) << error;
    EXPECT_EQ(msg.num_visibility, 0);
    EXPECT_EQ(static_cast<size_t>(msg.getEncodedSize()),
              measurementPacketSize(static_cast<int>(seen.measurement.cells.size()), 0));
    ASSERT_TRUE(fromLcm(msg, &out, &error)) << error;
    EXPECT_TRUE(out.measurement.visibility.empty());
    EXPECT_FALSE(hasOcclusion(out.measurement));
  }
  TeamMeasurement short_visibility = in;
  short_visibility.measurement.visibility.pop_back();
  EXPECT_FALSE(toLcm(short_visibility, &msg, &error));
  EXPECT_NE(error.find("visibility has"), std::string::npos) << error;
}

// Version 3 (no visibility; its fingerprint computed by lcm-gen from the
// type before the change) is refused as old_format, naming the version.
TEST(VisibilityWire, VersionThreePacketsAreOldFormat) {
  constexpr int64_t kVersion3Fingerprint = -888930261606929058;
  std::vector<uint8_t> bytes(156 + 20 * 4, 0);
  for (int i = 0; i < 8; ++i) bytes[i] = static_cast<uint8_t>(static_cast<uint64_t>(kVersion3Fingerprint) >> (56 - 8 * i));
  RejectReason reason = RejectReason::kDecodeFailed;
  std::string detail;
  EXPECT_FALSE(checkPacket(PacketKind::kMeasurement, bytes.data(), bytes.size(), &reason, &detail));
  EXPECT_EQ(reason, RejectReason::kOldFormat);
  EXPECT_NE(detail.find("version 3 (no visibility)"), std::string::npos) << detail;
  EXPECT_NE(detail.find("this build speaks version 4"), std::string::npos) << detail;
  EXPECT_EQ(unik_lcm::measurement_t::VERSION, 4);
}

class VisibilityLinkTest : public ::testing::Test {
 protected:
  void receive(const std::vector<uint8_t>& bytes) { link.onPacket("UNIK_TEAM_MEAS", bytes.data(), bytes.size(), 10); }
  uint64_t peerRejected(int robot, const std::string& reason) {
    const LinkStats s = link.stats();
    const auto peer = s.peers.find(robot);
    if (peer == s.peers.end()) return 0;
    const auto it = peer->second.rejected.find(reason);
    return it == peer->second.rejected.end() ? 0 : it->second;
  }
  // A signed packet of `tm` whose visibility the wire carries as given.
  std::vector<uint8_t> packetWithVisibility(const TeamMeasurement& tm, std::vector<double> visibility) {
    unik_lcm::measurement_t msg;
    std::string error;
    TeamMeasurement seen = tm;
    seen.measurement.visibility.clear();
    EXPECT_TRUE(toLcm(seen, &msg, &error)) << error;
    msg.visibility = std::move(visibility);
    msg.num_visibility = static_cast<int16_t>(msg.visibility.size());
    return testing::signedPacket(msg, "UNIK_TEAM_MEAS", auth);
  }

  testing::Scene scene;
  Rng rng{21};
  Authenticator auth{testing::testKey(), testing::testMission(), testing::testRoster(), testing::testRobotKeys()};
  TeamLink link{testing::linkParams(0, 3), auth};
};

// A NaN or out-of-range visibility, or one of the wrong length, in a packet
// signed by a teammate: counted by validateMeasurement's reason, nothing
// handed over; a valid one is handed over with its visibility.
TEST_F(VisibilityLinkTest, BadVisibilityIsACountedRefusalWithNothingHandedOver) {
  const TeamMeasurement tm{scene.sense(1, 0, rng), 1001, 5};
  const size_t rows = tm.measurement.cells.size();
  std::vector<double> nan(rows, 0.5);
  nan[1] = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> negative(rows, 0.5);
  negative[0] = -0.1;
  std::vector<double> above(rows, 0.5);
  above[rows - 1] = 1.1;
  receive(packetWithVisibility(tm, nan));
  receive(packetWithVisibility(tm, negative));
  receive(packetWithVisibility(tm, above));
  receive(packetWithVisibility(tm, std::vector<double>(rows - 1, 0.5)));
  receive(packetWithVisibility(tm, std::vector<double>(rows + 1, 0.5)));
  EXPECT_EQ(peerRejected(1, "non_finite"), 1u);
  EXPECT_EQ(peerRejected(1, "value_out_of_range"), 2u);
  EXPECT_EQ(peerRejected(1, "length_mismatch"), 2u);
  TeamMeasurement out;
  EXPECT_FALSE(link.popPeerMeasurement(&out));
  std::vector<double> good(rows, 0.25);
  good[0] = 0.0;
  receive(packetWithVisibility(tm, good));
  ASSERT_TRUE(link.popPeerMeasurement(&out));
  EXPECT_EQ(out.measurement.visibility, good);
}

// A durable log keeps each measurement's visibility: the belief rebuilt
// from it is the robot's (occupancy integrates in canonical order: bit for
// bit), and not the belief of the same rows taken as fully seen.
TEST(VisibilityWire, DurableLogKeepsVisibilityAndRebuildsTheRobotsBelief) {
  char name[] = "/tmp/unik_visibility_log_XXXXXX";
  const std::string dir = mkdtemp(name);
  const std::string path = dir + "/measurements.lcmlog";
  const testing::Scene scene;
  Rng rng(8);
  EstimatorConfig config;
  config.robot_id = 1;
  config.team_size = 3;
  config.grid = scene.grid;
  config.max_rows = scene.actions.maxFovSize();
  config.inference = InferenceMethod::kOccupancy;
  const Authenticator auth(testing::testKey(), testing::testMission(), testing::testRoster(), testing::testRobotKeys());
  std::string error;
  auto robot = makeEstimator(config.inference, config.grid, config.params);
  auto blind = makeEstimator(config.inference, config.grid, config.params);
  std::vector<TeamMeasurement> all;
  {
    auto writer = DurableLogWriter::open(path, config, &auth, false, nullptr, &error);
    ASSERT_TRUE(writer) << error;
    for (uint64_t s = 0; s < 12; ++s) {
      all.push_back(occluded(scene, 1, s, rng));
      robot->integrate(all.back().measurement);
      Measurement seen = all.back().measurement;
      seen.visibility.clear();
      blind->integrate(seen);
      ASSERT_TRUE(writer->append(all.back(), 1, &error)) << error;
    }
  }
  LogContents log;
  ASSERT_TRUE(readDurableLog(path, &auth, &log, &error)) << error;
  ASSERT_EQ(log.measurements.size(), all.size());
  for (size_t i = 0; i < all.size(); ++i) EXPECT_EQ(log.measurements[i].measurement.visibility, all[i].measurement.visibility);
  const auto rebuilt = rebuildEstimator(log);
  EXPECT_TRUE(rebuilt->mean() == robot->mean());
  EXPECT_GT((rebuilt->mean() - blind->mean()).cwiseAbs().maxCoeff(), 1e-6);
  std::system(("rm -rf '" + dir + "'").c_str());
}

}  // namespace
}  // namespace unik::team
