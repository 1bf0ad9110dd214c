// Raw packet checks: sizes of the wire types, and that nothing a checked
// packet can hold makes the generated decoders throw or over-read.
#include <gtest/gtest.h>

#include <stdexcept>

#include <unik_lcm/estimator_config_t.hpp>
#include <unik_lcm/heartbeat_t.hpp>
#include <unik_lcm/measurement_t.hpp>
#include <unik_lcm/request_t.hpp>

#include "lcm_test_util.hpp"
#include "unik_search/lcm/packet.hpp"

namespace unik::team {
namespace {

unik_lcm::measurement_t measurementWithRows(int rows) {
  unik_lcm::measurement_t m{};
  m.version = unik_lcm::measurement_t::VERSION;
  m.robot_id = 1;
  m.boot_epoch = 5;
  m.num_rows = static_cast<int16_t>(rows);
  m.num_receivers = 0;
  m.cells.assign(rows, 3);
  m.y.assign(rows, 0.25);
  m.ranges.assign(rows, 2.0);
  return m;
}

template <typename T>
std::vector<uint8_t> encode(const T& msg) {
  std::vector<uint8_t> bytes(static_cast<size_t>(msg.getEncodedSize()));
  EXPECT_EQ(msg.encode(bytes.data(), 0, static_cast<int>(bytes.size())), static_cast<int>(bytes.size()));
  return bytes;
}

TEST(LcmPacket, MeasurementSizeFormulaMatchesLcmEncoding) {
  for (int rows = 0; rows <= unik_lcm::measurement_t::MAX_ROWS; ++rows) {
    for (int receivers : {0, 3, kMaxReceivers}) {
      unik_lcm::measurement_t m = measurementWithRows(rows);
      m.receivers.resize(static_cast<size_t>(receivers));
      m.num_receivers = static_cast<int16_t>(receivers);
      EXPECT_EQ(static_cast<size_t>(m.getEncodedSize()), measurementPacketSize(rows, receivers));
      m.visibility.assign(static_cast<size_t>(rows), 0.5);
      m.num_visibility = static_cast<int16_t>(rows);
      EXPECT_EQ(static_cast<size_t>(m.getEncodedSize()), measurementPacketSize(rows, receivers, true));
    }
  }
  EXPECT_EQ(minPacketSize(PacketKind::kMeasurement), measurementPacketSize(1, 0));
  EXPECT_EQ(maxPacketSize(PacketKind::kMeasurement),
            measurementPacketSize(unik_lcm::measurement_t::MAX_ROWS, kMaxReceivers, true));
}

// [bytes] the largest team packet that LCM (udpm, short message: an 8-byte
// header and the channel name with its NUL) sends in one UDP datagram that
// fits a 1500-byte Ethernet frame unfragmented (IPv4 20 + UDP 8 bytes of
// headers), with the default channel names.
constexpr size_t kOneFrame = 1500 - 20 - 8 - 8 - sizeof("UNIK_TEAM_HEARTBEAT");

// Receiver MACs (18 bytes each) take the room of heartbeat sources and
// request ranges (18 bytes each; TeamLink lists one fewer per MAC), so those
// stay one datagram in any team; a measurement does while 20 * rows + 18 *
// receivers <= 1286, 28 * rows with visibility (the paper's 20 rows: a team
// of up to 50, 41 with visibility).
TEST(LcmPacket, EverySignedTypeFitsOneDatagram) {
  for (int receivers : {0, 7, kMaxReceivers}) {
    unik_lcm::heartbeat_t hb{};
    hb.num_sources = static_cast<int16_t>(unik_lcm::heartbeat_t::MAX_SOURCES - receivers);
    hb.sources.resize(static_cast<size_t>(hb.num_sources));
    hb.num_receivers = static_cast<int16_t>(receivers);
    hb.receivers.resize(static_cast<size_t>(receivers));
    EXPECT_EQ(hb.getEncodedSize(), 193 + 18 * hb.num_sources + 18 * receivers);
    EXPECT_LE(static_cast<size_t>(hb.getEncodedSize()), kOneFrame) << receivers;
    unik_lcm::request_t rq{};
    rq.num_ranges = static_cast<int16_t>(unik_lcm::request_t::MAX_RANGES - receivers);
    rq.ranges.resize(static_cast<size_t>(rq.num_ranges));
    rq.num_receivers = static_cast<int16_t>(receivers);
    rq.receivers.resize(static_cast<size_t>(receivers));
    EXPECT_EQ(rq.getEncodedSize(), 151 + 18 * rq.num_ranges + 18 * receivers);
    EXPECT_LE(static_cast<size_t>(rq.getEncodedSize()), kOneFrame) << receivers;
  }
  EXPECT_LE(measurementPacketSize(20, 49), kOneFrame);
  EXPECT_GT(measurementPacketSize(20, 50), kOneFrame);
  EXPECT_LE(measurementPacketSize(20, 40, true), kOneFrame);
  EXPECT_GT(measurementPacketSize(20, 41, true), kOneFrame);
  // The bounds checkPacket uses: every count at its maximum (the .lcm sizes).
  EXPECT_EQ(maxPacketSize(PacketKind::kHeartbeat), 193u + 18 * unik_lcm::heartbeat_t::MAX_SOURCES + 18 * kMaxReceivers);
  EXPECT_EQ(maxPacketSize(PacketKind::kRequest), 151u + 18 * unik_lcm::request_t::MAX_RANGES + 18 * kMaxReceivers);
}

// The paper's sensor (90 deg, 5 cells) and a longer one: the largest field of
// view of a 16x16 grid, sensed for real, in a team of 8 (7 receiver MACs),
// encodes to one frame's datagram.
TEST(LcmPacket, LargestFieldOfViewEncodesToOneDatagram) {
  for (double range : {5.0, 7.0}) {
    GridGeometry grid;  // 16 x 16
    FovParams fov;
    fov.max_range_cells = range;
    const ActionSet actions(grid, fov);
    ASSERT_LE(actions.maxFovSize(), unik_lcm::measurement_t::MAX_ROWS) << "range " << range;
    int largest = actions.feasibleIds().front();
    for (int id : actions.feasibleIds()) {
      if (actions.fov(id).size() > actions.fov(largest).size()) largest = id;
    }
    SensorModel model;
    model.fov = fov;
    const SimulatedSensor sensor(World::fromTargets(grid, {5}), model);
    Rng rng(3);
    TeamMeasurement tm{sensor.sense(SensingAction::fromId(largest), 2, 9, rng), 77, 88};
    const Authenticator auth(testing::testKey(), testing::testMission(), testing::testRoster(), testing::testRobotKeys());
    const std::vector<uint8_t> bytes = testing::signedMeasurement(tm, auth);
    EXPECT_EQ(bytes.size(), measurementPacketSize(actions.maxFovSize(), testing::kTestRosterRobots - 1));
    EXPECT_LE(bytes.size(), kOneFrame) << actions.maxFovSize() << " rows";
  }
}

TEST(LcmPacket, AcceptsWellFormedPacketsOfEachKind) {
  RejectReason reason;
  std::string detail;
  const auto meas = encode(measurementWithRows(7));
  EXPECT_TRUE(checkPacket(PacketKind::kMeasurement, meas.data(), meas.size(), &reason, &detail)) << detail;
  unik_lcm::heartbeat_t hb{};
  hb.num_sources = 2;
  hb.sources.resize(2);
  const auto hbb = encode(hb);
  EXPECT_TRUE(checkPacket(PacketKind::kHeartbeat, hbb.data(), hbb.size(), &reason, &detail)) << detail;
  unik_lcm::estimator_config_t config{};
  config.inference = "unik";
  config.swap_weighting = "radial_gaussian";
  config.occupancy_support_rule = "probability";  // every string field filled: the layout's bound counts each
  const auto cb = encode(config);
  EXPECT_TRUE(checkPacket(PacketKind::kEstimatorConfig, cb.data(), cb.size(), &reason, &detail)) << detail;
}

TEST(LcmPacket, RejectsEachMalformationWithItsReason) {
  const auto good = encode(measurementWithRows(4));
  RejectReason reason;
  std::string detail;
  auto check = [&](std::vector<uint8_t> bytes) {
    EXPECT_FALSE(checkPacket(PacketKind::kMeasurement, bytes.data(), bytes.size(), &reason, &detail));
    return reason;
  };
  EXPECT_EQ(check({good.begin(), good.begin() + 20}), RejectReason::kTooShort);
  std::vector<uint8_t> huge(maxPacketSize(PacketKind::kMeasurement) + 1, 0);
  EXPECT_EQ(check(huge), RejectReason::kTooLong);
  auto foreign = good;
  foreign[0] ^= 1;
  EXPECT_EQ(check(foreign), RejectReason::kBadFingerprint);
  auto negative = good;  // num_rows at bytes 58-59 (after the 58-byte header)
  negative[58] = 0xff;
  negative[59] = 0xff;
  EXPECT_EQ(check(negative), RejectReason::kBadLength);
  EXPECT_NE(detail.find("num_rows = -1"), std::string::npos) << detail;
  auto more_rows = good;
  more_rows[59] = 5;  // says 5 rows, carries 4
  EXPECT_EQ(check(more_rows), RejectReason::kBadLength);
  // num_receivers at bytes 51-52: negative, over the maximum, or more than the packet carries.
  auto negative_receivers = good;
  negative_receivers[kReceiverCountOffset] = 0xff;
  EXPECT_EQ(check(negative_receivers), RejectReason::kBadLength);
  EXPECT_NE(detail.find("num_receivers = -"), std::string::npos) << detail;
  auto too_many = good;
  too_many[kReceiverCountOffset + 1] = kMaxReceivers + 1;
  EXPECT_EQ(check(too_many), RejectReason::kBadLength);
  EXPECT_NE(detail.find("num_receivers = 64 is outside [0, 63]"), std::string::npos) << detail;
  auto missing_entry = good;
  missing_entry[kReceiverCountOffset + 1] = 1;  // says one entry, carries none
  EXPECT_EQ(check(missing_entry), RejectReason::kBadLength);
  auto trailing = good;
  trailing.push_back(0);
  EXPECT_EQ(check(trailing), RejectReason::kBadLength);
  // Without the check, LCM's own decoder throws on the negative length.
  unik_lcm::measurement_t decoded;
  EXPECT_THROW(decoded.decode(negative.data(), 0, static_cast<int>(negative.size())), std::length_error);
}

// Receiver MAC entries name each receiver once, in increasing id order
// (observers' negative ids first), never the sender: anything else is
// counted as bad_receivers before the tag is checked.
TEST(LcmPacket, RefusesMalformedReceiverEntries) {
  auto withReceivers = [](std::vector<int> ids) {
    unik_lcm::measurement_t m = measurementWithRows(3);  // robot 1's
    for (int id : ids) m.receivers.push_back({static_cast<int16_t>(id), {}});
    m.num_receivers = static_cast<int16_t>(ids.size());
    return encode(m);
  };
  RejectReason reason = RejectReason::kDecodeFailed;
  std::string detail;
  for (const auto& ids : std::vector<std::vector<int>>{{-2, -1, 0, 2, 3}, {}, {0}, {-1}}) {
    const auto bytes = withReceivers(ids);
    EXPECT_TRUE(checkPacket(PacketKind::kMeasurement, bytes.data(), bytes.size(), &reason, &detail)) << detail;
  }
  const std::vector<std::pair<std::vector<int>, std::string>> bad{
      {{0, 0}, "receivers[1] names 0 after 0"},
      {{2, 0}, "receivers[1] names 0 after 2"},
      {{0, -1}, "receivers[1] names -1 after 0"},
      {{-1, 1, 2}, "receivers[1] names 1, its own sender"}};
  for (const auto& [ids, expected] : bad) {
    const auto bytes = withReceivers(ids);
    EXPECT_FALSE(checkPacket(PacketKind::kMeasurement, bytes.data(), bytes.size(), &reason, &detail)) << expected;
    EXPECT_EQ(reason, RejectReason::kBadReceivers) << expected;
    EXPECT_NE(detail.find(expected), std::string::npos) << detail;
  }
  EXPECT_STREQ(toString(RejectReason::kBadReceivers), "bad_receivers");
}

// What checkPacket says of `size` zero bytes under `fingerprint` (an older wire format's).
RejectReason checkWithFingerprint(PacketKind kind, int64_t fingerprint, size_t size, std::string* detail) {
  std::vector<uint8_t> bytes(size, 0);
  for (int i = 0; i < 8; ++i) bytes[i] = static_cast<uint8_t>(static_cast<uint64_t>(fingerprint) >> (56 - 8 * i));
  RejectReason reason = RejectReason::kDecodeFailed;
  EXPECT_FALSE(checkPacket(kind, bytes.data(), bytes.size(), &reason, detail));
  return reason;
}

// Wire format change (version 2 adds mission_id): a version 1 packet, of
// any size, is refused by its fingerprint as old_format, not misread.
TEST(LcmPacket, RefusesVersionOnePacketsAsOldFormat) {
  const struct {
    PacketKind kind;
    int64_t v1_fingerprint;
    size_t v1_size;
  } cases[] = {{PacketKind::kMeasurement, 5912117660151755164, 74 + 20 * 4},
               {PacketKind::kHeartbeat, 2913392742639398467, 69},
               {PacketKind::kRequest, 4374324068070705063, 69 + 18}};
  for (const auto& c : cases) {
    std::string detail;
    EXPECT_EQ(checkWithFingerprint(c.kind, c.v1_fingerprint, c.v1_size, &detail), RejectReason::kOldFormat)
        << toString(c.kind);
    EXPECT_NE(detail.find("version 1"), std::string::npos) << detail;
  }
}

// Receiver MACs (measurement and request version 3, heartbeat version 4):
// a packet of the signature-only format, of any size, is refused by its
// fingerprint as old_format.
TEST(LcmPacket, RefusesPacketsWithoutReceiverMacsAsOldFormat) {
  const struct {
    PacketKind kind;
    int64_t fingerprint;
    size_t size;
    const char* old_version;
  } cases[] = {{PacketKind::kMeasurement, 2416811579100223506, 154 + 20 * 4, "version 2"},
               {PacketKind::kHeartbeat, 5025301725106237357, 187, "version 3"},
               {PacketKind::kRequest, -5091606276058845483, 149 + 18, "version 2"}};
  for (const auto& c : cases) {
    std::string detail;
    EXPECT_EQ(checkWithFingerprint(c.kind, c.fingerprint, c.size, &detail), RejectReason::kOldFormat)
        << toString(c.kind);
    EXPECT_NE(detail.find(std::string(c.old_version) + " (no receiver MACs)"), std::string::npos) << detail;
  }
  EXPECT_EQ(unik_lcm::measurement_t::VERSION, 4);  // 4: visibility (test_visibility_wire.cpp)
  EXPECT_EQ(unik_lcm::heartbeat_t::VERSION, 5);  // 5: the declaration (issue 18)
  EXPECT_EQ(unik_lcm::request_t::VERSION, 3);
}

// Estimator config version 3 adds the row robustness (issue 18's robust
// method): a version 2 config (its fingerprint, computed by lcm-gen from the
// type before the change) is refused as old_format, naming the version.
// Version 4 adds the writing robot's signature (issue 19): a version 3
// config (fingerprint printed by the build before the change) is refused too.
TEST(LcmPacket, RefusesVersionTwoAndThreeEstimatorConfigsAsOldFormat) {
  std::string detail;
  EXPECT_EQ(checkWithFingerprint(PacketKind::kEstimatorConfig, 7406080558236851289, 400, &detail),
            RejectReason::kOldFormat);
  EXPECT_NE(detail.find("version 2 (no row robustness)"), std::string::npos) << detail;
  ASSERT_NE(unik_lcm::estimator_config_t::getHash(), 5473084404113090861);
  EXPECT_EQ(checkWithFingerprint(PacketKind::kEstimatorConfig, 5473084404113090861, 400, &detail),
            RejectReason::kOldFormat);
  EXPECT_NE(detail.find("version 3 (no robot signature)"), std::string::npos) << detail;
  EXPECT_NE(detail.find("version 4"), std::string::npos) << detail;
  EXPECT_EQ(unik_lcm::estimator_config_t::VERSION, 4);
}

// Heartbeat version 3 adds the pose, mission state and counts: a version 2
// heartbeat (fingerprint of the v2 schema, 85 + 18 n bytes) is old_format too.
TEST(LcmPacket, RefusesVersionTwoHeartbeatsAsOldFormat) {
  const int64_t v2_fingerprint = -796550959194421765;
  ASSERT_NE(v2_fingerprint, unik_lcm::heartbeat_t::getHash());
  for (size_t sources : {0, 3}) {
    std::string detail;
    EXPECT_EQ(checkWithFingerprint(PacketKind::kHeartbeat, v2_fingerprint, 85 + 18 * sources, &detail),
              RejectReason::kOldFormat);
    EXPECT_NE(detail.find("version 2"), std::string::npos) << detail;
    EXPECT_NE(detail.find("version 5"), std::string::npos) << detail;
  }
  // The v5 header: 51 bytes as before plus 2 of receiver count, 42 of
  // status, 2 of source count, 64 of the robot's signature, 32 of tag.
  unik_lcm::heartbeat_t hb{};
  EXPECT_EQ(hb.getEncodedSize(), 193);
  EXPECT_EQ(minPacketSize(PacketKind::kHeartbeat), 193u);
}

// Heartbeat version 5 adds the declared mission state and P(done) (issue
// 18): a version 4 heartbeat (fingerprint printed by the build before the
// change) is refused as old_format, naming both versions.
TEST(LcmPacket, RefusesVersionFourHeartbeatsAsOldFormat) {
  const int64_t v4_fingerprint = 2697311407652133094;
  ASSERT_NE(v4_fingerprint, unik_lcm::heartbeat_t::getHash());
  std::string detail;
  EXPECT_EQ(checkWithFingerprint(PacketKind::kHeartbeat, v4_fingerprint, 189, &detail), RejectReason::kOldFormat);
  EXPECT_NE(detail.find("version 4 (no declaration)"), std::string::npos) << detail;
  EXPECT_NE(detail.find("version 5"), std::string::npos) << detail;
  EXPECT_EQ(unik_lcm::heartbeat_t::VERSION, 5);
}

TEST(LcmPacket, RejectsBadStringLengthsInConfig) {
  unik_lcm::estimator_config_t config{};
  config.inference = "unik";
  config.swap_weighting = "uniform";
  auto bytes = encode(config);
  RejectReason reason;
  std::string detail;
  auto zero_length = bytes;  // inference length field at bytes 37-40
  zero_length[37] = zero_length[38] = zero_length[39] = zero_length[40] = 0;
  EXPECT_FALSE(checkPacket(PacketKind::kEstimatorConfig, zero_length.data(), zero_length.size(), &reason, &detail));
  EXPECT_EQ(reason, RejectReason::kBadLength);
  auto huge_length = bytes;
  huge_length[37] = 0x7f;
  EXPECT_FALSE(checkPacket(PacketKind::kEstimatorConfig, huge_length.data(), huge_length.size(), &reason, &detail));
  EXPECT_EQ(reason, RejectReason::kBadLength);
}

// Property: random corruptions of valid packets either fail the check or
// decode to exactly their size. (The fuzzer explores this further.)
TEST(LcmPacket, CheckedPacketsAlwaysDecode) {
  Rng rng(11);
  int accepted = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    auto bytes = encode(measurementWithRows(1 + static_cast<int>(rng.uniformInt(64))));
    const int flips = 1 + static_cast<int>(rng.uniformInt(3));
    for (int f = 0; f < flips; ++f) {
      // Bias towards the length field to hit the interesting cases.
      const size_t at = rng.uniform() < 0.5 ? 40 + rng.uniformInt(2) : rng.uniformInt(bytes.size());
      bytes[at] = static_cast<uint8_t>(rng.next());
    }
    if (rng.uniform() < 0.2) bytes.resize(rng.uniformInt(bytes.size() + 1));
    RejectReason reason;
    if (!checkPacket(PacketKind::kMeasurement, bytes.data(), bytes.size(), &reason, nullptr)) continue;
    ++accepted;
    unik_lcm::measurement_t m;
    ASSERT_EQ(m.decode(bytes.data(), 0, static_cast<int>(bytes.size())), static_cast<int>(bytes.size()));
  }
  EXPECT_GT(accepted, 1000);
}

}  // namespace
}  // namespace unik::team
