// Team key files, the MAC, conversions and the sequence sets.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <fstream>

#include <unik_lcm/estimator_config_t.hpp>
#include <unik_lcm/measurement_t.hpp>

#include "lcm_test_util.hpp"
#include "unik_search/lcm/conversions.hpp"
#include "unik_search/lcm/sequence_set.hpp"

namespace unik {
namespace team {
namespace {

class TempDir {
 public:
  TempDir() {
    char name[] = "/tmp/unik_lcm_test_XXXXXX";
    path_ = mkdtemp(name);
  }
  ~TempDir() { std::system(("rm -rf '" + path_ + "'").c_str()); }
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

void writeFile(const std::string& path, const std::string& text, mode_t mode) {
  std::ofstream(path, std::ios::binary) << text;
  chmod(path.c_str(), mode);
}

TEST(TeamKeyFile, GeneratedKeyIsPrivateLoadsAndIsNotOverwritten) {
  TempDir dir;
  std::string error;
  ASSERT_TRUE(TeamKey::generate(dir.file("team.key"), &error)) << error;
  struct stat st {};
  ASSERT_EQ(stat(dir.file("team.key").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  TeamKey a, b;
  EXPECT_TRUE(TeamKey::load(dir.file("team.key"), &a, &error)) << error;
  EXPECT_FALSE(TeamKey::generate(dir.file("team.key"), &error));
  ASSERT_TRUE(TeamKey::generate(dir.file("other.key"), &error)) << error;
  ASSERT_TRUE(TeamKey::load(dir.file("other.key"), &b, &error));
  EXPECT_NE(a.bytes(), b.bytes());
}

TEST(TeamKeyFile, RefusesMissingShortAndExposedKeysWithClearMessages) {
  TempDir dir;
  TeamKey key;
  std::string error;
  EXPECT_FALSE(TeamKey::load(dir.file("missing.key"), &key, &error));
  EXPECT_NE(error.find("No such file"), std::string::npos) << error;
  EXPECT_NE(error.find("keygen"), std::string::npos) << error;

  const std::string hex(64, 'a');
  writeFile(dir.file("world.key"), hex + "\n", 0644);
  EXPECT_FALSE(TeamKey::load(dir.file("world.key"), &key, &error));
  EXPECT_NE(error.find("chmod 600"), std::string::npos) << error;
  EXPECT_NE(error.find("0644"), std::string::npos) << error;
  writeFile(dir.file("group.key"), hex, 0640);
  EXPECT_FALSE(TeamKey::load(dir.file("group.key"), &key, &error));

  writeFile(dir.file("short.key"), std::string(40, 'a'), 0600);
  EXPECT_FALSE(TeamKey::load(dir.file("short.key"), &key, &error));
  EXPECT_NE(error.find("too short"), std::string::npos) << error;
  writeFile(dir.file("nothex.key"), std::string(63, 'a') + "g", 0600);
  EXPECT_FALSE(TeamKey::load(dir.file("nothex.key"), &key, &error));
  EXPECT_NE(error.find("non-hex"), std::string::npos) << error;

  writeFile(dir.file("ok.key"), "0123456789abcdef0123456789ABCDEF0123456789abcdef0123456789abcdef\n", 0600);
  ASSERT_TRUE(TeamKey::load(dir.file("ok.key"), &key, &error)) << error;
  EXPECT_EQ(key.bytes()[0], 0x01);
  EXPECT_EQ(key.bytes()[31], 0xef);
  writeFile(dir.file("raw.key"), std::string(32, '\x07'), 0400);
  ASSERT_TRUE(TeamKey::load(dir.file("raw.key"), &key, &error)) << error;
  EXPECT_EQ(key.bytes()[5], 7);
}

TEST(Authenticator, TagCoversEveryByteTheChannelAndTheKey) {
  const Authenticator auth(testing::testKey());
  std::vector<uint8_t> packet(100);
  for (size_t i = 0; i < packet.size(); ++i) packet[i] = static_cast<uint8_t>(i);
  auth.sign("UNIK_TEAM_MEAS", packet.data(), packet.size());
  EXPECT_TRUE(auth.verify("UNIK_TEAM_MEAS", packet.data(), packet.size()));
  EXPECT_FALSE(auth.verify("UNIK_TEAM_HEARTBEAT", packet.data(), packet.size()));
  EXPECT_FALSE(Authenticator(testing::testKey(1)).verify("UNIK_TEAM_MEAS", packet.data(), packet.size()));
  for (size_t i = 0; i < packet.size(); ++i) {
    auto tampered = packet;
    tampered[i] ^= 0x10;
    EXPECT_FALSE(auth.verify("UNIK_TEAM_MEAS", tampered.data(), tampered.size())) << "byte " << i;
  }
  EXPECT_FALSE(auth.verify("UNIK_TEAM_MEAS", packet.data(), 20));
}

TEST(Conversions, MeasurementRoundTripIsBitExact) {
  const testing::Scene scene;
  Rng rng(5);
  TeamMeasurement in{scene.sense(2, 41, rng), 1700000000123456, 1700000000999999};
  in.measurement.y[0] = 0.1 + 0.2;  // not representable in float
  unik_lcm::measurement_t msg;
  std::string error;
  ASSERT_TRUE(toLcm(in, &msg, &error)) << error;
  TeamMeasurement out;
  ASSERT_TRUE(fromLcm(msg, &out, &error)) << error;
  EXPECT_EQ(out.measurement.agent_id, 2);
  EXPECT_EQ(out.measurement.sequence, 41u);
  EXPECT_EQ(out.boot_epoch, in.boot_epoch);
  EXPECT_EQ(out.sender_utime, in.sender_utime);
  EXPECT_EQ(out.measurement.action, in.measurement.action);
  EXPECT_EQ(out.measurement.cells, in.measurement.cells);
  EXPECT_EQ(out.measurement.ranges, in.measurement.ranges);
  ASSERT_EQ(out.measurement.y.size(), in.measurement.y.size());
  for (size_t q = 0; q < in.measurement.y.size(); ++q) {
    EXPECT_EQ(std::memcmp(&out.measurement.y[q], &in.measurement.y[q], sizeof(double)), 0);
  }
}

TEST(Conversions, RefusesWhatTheWireCannotCarry) {
  TeamMeasurement tm;
  tm.boot_epoch = 1;
  tm.measurement.cells.assign(65, 0);
  tm.measurement.y.assign(65, 0.0);
  tm.measurement.ranges.assign(65, 1.0);
  unik_lcm::measurement_t msg;
  std::string error;
  EXPECT_FALSE(toLcm(tm, &msg, &error));
  EXPECT_NE(error.find("65 rows"), std::string::npos) << error;
  msg.sequence = -1;
  msg.boot_epoch = 3;
  EXPECT_FALSE(fromLcm(msg, &tm, &error));
  msg.sequence = 1;
  msg.boot_epoch = -1;
  EXPECT_FALSE(fromLcm(msg, &tm, &error));
}

EstimatorConfig unusualConfig() {
  EstimatorConfig c;
  c.robot_id = 2;
  c.team_size = 5;
  c.inference = InferenceMethod::kLu;
  c.max_rows = 23;
  c.grid.width = 9;
  c.grid.height = 7;
  c.grid.cell_size_m = 12.5;
  UnikParams& u = c.params.unik;
  u.prior_variance = 0.7;
  u.regularization = 3e-6;
  u.detection_threshold = 0.45;
  u.field_radial_cells = 1.5;
  u.field_angular_deg = 20.0;
  u.swap_weighting = SwapWeighting::kUniform;
  u.swap_radial_sigma_cells = 0.8;
  u.model_location = false;
  u.binarize_observations = true;
  u.range_dependent_variance = false;
  u.constant_variance = 0.01;
  u.detection.coefficient = 0.004;
  u.detection.exponent = 1.5;
  u.keep_square_root = true;
  c.params.nats.a = 0.2;
  c.params.nats.b = 2.0;
  c.params.nats.em_iterations = 12;
  c.params.nats.initial_gamma = 1e7;
  c.params.nats.detection.coefficient = 0.006;
  c.params.nats.detection.exponent = 2.5;
  return c;
}

// Adding a field to these structs needs a field in estimator_config_t, or
// unik_replay would rebuild a different estimator.
static_assert(sizeof(UnikParams) == 96, "UnikParams changed: update estimator_config_t and configFields");
static_assert(sizeof(NatsParams) == 48, "NatsParams changed: update estimator_config_t and configFields");

TEST(Conversions, EstimatorConfigRoundTripsEveryField) {
  const EstimatorConfig in = unusualConfig();
  unik_lcm::estimator_config_t msg;
  toLcm(in, &msg);
  EstimatorConfig out;
  std::string error;
  ASSERT_TRUE(fromLcm(msg, &out, &error)) << error;
  EXPECT_EQ(configDifference(in, out), "");
  EXPECT_EQ(configFields(in), configFields(out));
  EstimatorConfig defaults;
  for (const auto& [name, value] : configFields(defaults)) {
    bool differs = false;
    for (const auto& [name2, value2] : configFields(in)) differs |= name2 == name && value2 != value;
    EXPECT_TRUE(differs) << name << " is not exercised by this test";
  }
  out.params.unik.field_angular_deg = 21.0;
  EXPECT_NE(configDifference(in, out).find("field_angular_deg"), std::string::npos);
  msg.inference = "kalman";
  EXPECT_FALSE(fromLcm(msg, &out, &error));
  EXPECT_NE(error.find("kalman"), std::string::npos);
}

// The occupancy filter has no fields of its own in estimator_config_t: its
// sensor model is derived from UnIK's (occupancySensorFromUnik) and its prior
// and support rule are the defaults. A new OccupancyParams field needs one.
static_assert(sizeof(OccupancyParams) == 56, "OccupancyParams changed: update estimator_config_t and configFields");

TEST(Conversions, OccupancyConfigRebuildsTheSameFilterModel) {
  EstimatorConfig in = unusualConfig();
  in.inference = InferenceMethod::kOccupancy;
  occupancySensorFromUnik(&in.params);
  unik_lcm::estimator_config_t msg;
  toLcm(in, &msg);
  EXPECT_EQ(msg.inference, "occupancy");
  EstimatorConfig out;
  std::string error;
  ASSERT_TRUE(fromLcm(msg, &out, &error)) << error;
  EXPECT_EQ(out.inference, InferenceMethod::kOccupancy);
  const OccupancyParams& o = out.params.occupancy;
  EXPECT_EQ(o.target_detection.coefficient, 0.004);
  EXPECT_EQ(o.empty_detection.exponent, 1.5);
  EXPECT_EQ(o.location.radial_sigma_cells, 0.8);
  EXPECT_EQ(o.prior_probability, OccupancyParams{}.prior_probability);
}

TEST(SequenceSet, TracksPrefixGapsAndMissingRanges) {
  SequenceSet s;
  EXPECT_EQ(s.next(), 0);
  EXPECT_TRUE(s.insert(0));
  EXPECT_TRUE(s.insert(1));
  EXPECT_FALSE(s.insert(1));
  EXPECT_TRUE(s.insert(5));
  EXPECT_TRUE(s.insert(7));
  EXPECT_EQ(s.contiguous(), 2);
  EXPECT_EQ(s.next(), 8);
  EXPECT_EQ(s.size(), 4);
  EXPECT_EQ(s.countBelow(6), 3);
  using R = std::vector<std::pair<int64_t, int64_t>>;
  EXPECT_EQ(s.missing(10, 10, 100), (R{{2, 3}, {6, 1}, {8, 2}}));
  EXPECT_EQ(s.missing(10, 2, 100), (R{{2, 3}, {6, 1}}));
  EXPECT_EQ(s.missing(10, 10, 2), (R{{2, 2}, {4, 1}, {6, 1}, {8, 2}}));
  for (int64_t q : {2, 3, 4, 6}) EXPECT_TRUE(s.insert(q));
  EXPECT_EQ(s.contiguous(), 8);
  EXPECT_TRUE(s.contains(7));
  EXPECT_FALSE(s.contains(8));
  EXPECT_TRUE(s.missing(8, 10, 10).empty());
}

}  // namespace
}  // namespace team
}  // namespace unik
