// Durable log: append/reload, damaged tails, config checks, LCM log
// compatibility, and unik_replay rebuilding the belief to 1e-9. Also the
// LCM transport on memq://.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <thread>

#include <lcm/lcm-cpp.hpp>

#include "lcm_test_util.hpp"
#include "unik_search/lcm/durable_log.hpp"
#include "unik_search/lcm/lcm_transport.hpp"

namespace unik {
namespace team {
namespace {

class LogTest : public ::testing::Test {
 protected:
  LogTest() {
    char name[] = "/tmp/unik_lcm_log_XXXXXX";
    dir_ = mkdtemp(name);
    path_ = dir_ + "/measurements.lcmlog";
    config_.robot_id = 1;
    config_.team_size = 3;
    config_.grid = scene_.grid;
    config_.max_rows = scene_.actions.maxFovSize();
  }
  ~LogTest() override { std::system(("rm -rf '" + dir_ + "'").c_str()); }

  std::vector<TeamMeasurement> measurements(int n) {
    std::vector<TeamMeasurement> out;
    for (int i = 0; i < n; ++i) {
      const int robot = i % 3;
      out.push_back({scene_.sense(robot, static_cast<uint64_t>(i / 3), rng_), 1000 + robot, 5000 + i});
    }
    return out;
  }

  testing::Scene scene_;
  Rng rng_{8};
  Authenticator auth_{testing::testKey()};
  EstimatorConfig config_;
  std::string dir_, path_;
};

void expectNear(const Eigen::VectorXd& a, const Eigen::VectorXd& b, double tolerance) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_LE((a - b).cwiseAbs().maxCoeff(), tolerance) << "a = " << a.transpose() << "\nb = " << b.transpose();
}

TEST_F(LogTest, ReloadsEverythingAppendedAndContinues) {
  const auto all = measurements(30);
  std::string error;
  {
    LogContents existing;
    auto writer = DurableLogWriter::open(path_, config_, &auth_, true, &existing, &error);
    ASSERT_TRUE(writer) << error;
    EXPECT_TRUE(existing.measurements.empty());
    for (int i = 0; i < 20; ++i) ASSERT_TRUE(writer->append(all[i], 1, &error)) << error;
  }  // a crash here loses nothing: every append was flushed
  LogContents existing;
  auto writer = DurableLogWriter::open(path_, config_, &auth_, true, &existing, &error);
  ASSERT_TRUE(writer) << error;
  ASSERT_EQ(existing.measurements.size(), 20u);
  EXPECT_TRUE(existing.warnings.empty());
  for (int i = 20; i < 30; ++i) ASSERT_TRUE(writer->append(all[i], 1, &error));
  writer.reset();
  LogContents log;
  ASSERT_TRUE(readDurableLog(path_, &auth_, &log, &error)) << error;
  ASSERT_EQ(log.measurements.size(), 30u);
  for (int i = 0; i < 30; ++i) {
    EXPECT_EQ(log.measurements[i].measurement.y, all[i].measurement.y);
    EXPECT_EQ(log.measurements[i].boot_epoch, all[i].boot_epoch);
  }
  EXPECT_EQ(configDifference(log.config, config_), "");
}

TEST_F(LogTest, RebuildsTheBeliefTheRobotHadToOneInABillion) {
  for (InferenceMethod method : {InferenceMethod::kUnik, InferenceMethod::kNats, InferenceMethod::kLu}) {
    std::remove(path_.c_str());
    config_.inference = method;
    std::string error;
    auto writer = DurableLogWriter::open(path_, config_, &auth_, false, nullptr, &error);
    ASSERT_TRUE(writer) << error;
    auto robot = makeEstimator(method, config_.grid, config_.params);
    auto halfway = robot->clone();
    const auto all = measurements(45);
    for (size_t i = 0; i < all.size(); ++i) {
      robot->integrate(all[i].measurement);
      ASSERT_TRUE(writer->append(all[i], 1, &error));
      if (i + 1 == 20) halfway = robot->clone();
    }
    LogContents log;
    ASSERT_TRUE(readDurableLog(path_, nullptr, &log, &error)) << error;
    const auto rebuilt = rebuildEstimator(log);
    expectNear(rebuilt->mean(), robot->mean(), 1e-9);
    expectNear(rebuilt->varianceDiagonal(), robot->varianceDiagonal(), 1e-9);
    const auto until20 = rebuildEstimator(log, 20);
    expectNear(until20->mean(), halfway->mean(), 1e-9);
    EXPECT_GT((until20->mean() - robot->mean()).cwiseAbs().maxCoeff(), 1e-3) << toString(method);
  }
}

TEST_F(LogTest, CutsADamagedTailAndKeepsTheRest) {
  std::string error;
  const auto all = measurements(10);
  {
    auto writer = DurableLogWriter::open(path_, config_, &auth_, true, nullptr, &error);
    for (const auto& m : all) ASSERT_TRUE(writer->append(m, 1, &error));
  }
  struct stat st {};
  stat(path_.c_str(), &st);
  ASSERT_EQ(truncate(path_.c_str(), st.st_size - 100), 0);  // a crash mid-write
  LogContents existing;
  auto writer = DurableLogWriter::open(path_, config_, &auth_, true, &existing, &error);
  ASSERT_TRUE(writer) << error;
  EXPECT_EQ(existing.measurements.size(), 9u);
  ASSERT_EQ(existing.warnings.size(), 1u);
  EXPECT_NE(existing.warnings[0].find("partly written"), std::string::npos) << existing.warnings[0];
  ASSERT_TRUE(writer->append(all[9], 1, &error));
  writer.reset();
  LogContents log;
  ASSERT_TRUE(readDurableLog(path_, &auth_, &log, &error));
  EXPECT_EQ(log.measurements.size(), 10u);
  EXPECT_TRUE(log.warnings.empty()) << log.warnings[0];
}

TEST_F(LogTest, RefusesALogOfAnotherConfigurationNamingTheField) {
  std::string error;
  ASSERT_TRUE(DurableLogWriter::open(path_, config_, &auth_, true, nullptr, &error));
  EstimatorConfig other = config_;
  other.params.unik.prior_variance = 2.0;
  EXPECT_FALSE(DurableLogWriter::open(path_, other, &auth_, true, nullptr, &error));
  EXPECT_NE(error.find("prior_variance"), std::string::npos) << error;
  std::ofstream(dir_ + "/junk.lcmlog") << "this is not a log";
  LogContents log;
  EXPECT_FALSE(readDurableLog(dir_ + "/junk.lcmlog", nullptr, &log, &error));
  EXPECT_FALSE(readDurableLog(dir_ + "/missing.lcmlog", nullptr, &log, &error));
  EXPECT_NE(error.find("missing.lcmlog"), std::string::npos);
}

TEST_F(LogTest, SkipsForgedEventsWhenAKeyIsGiven) {
  std::string error;
  const Authenticator forger(testing::testKey(3));
  {
    auto writer = DurableLogWriter::open(path_, config_, &forger, true, nullptr, &error);
    ASSERT_TRUE(writer) << error;
    for (const auto& m : measurements(4)) ASSERT_TRUE(writer->append(m, 1, &error));
  }
  LogContents log;
  ASSERT_TRUE(readDurableLog(path_, &auth_, &log, &error));
  EXPECT_TRUE(log.measurements.empty());
  EXPECT_EQ(log.warnings.size(), 4u);
  ASSERT_TRUE(readDurableLog(path_, nullptr, &log, &error));
  EXPECT_EQ(log.measurements.size(), 4u);
}

// LCM's own reader (what lcm-logplayer uses) reads the durable log.
TEST_F(LogTest, IsAnOrdinaryLcmLog) {
  std::string error;
  {
    auto writer = DurableLogWriter::open(path_, config_, &auth_, true, nullptr, &error);
    for (const auto& m : measurements(5)) ASSERT_TRUE(writer->append(m, 1234, &error));
  }
  lcm::LogFile file(path_, "r");
  ASSERT_TRUE(file.good());
  std::vector<std::string> channels;
  while (const lcm::LogEvent* event = file.readNextEvent()) {
    channels.push_back(event->channel);
    if (channels.size() > 1) {
      EXPECT_TRUE(auth_.verify(event->channel, static_cast<const uint8_t*>(event->data),
                               static_cast<size_t>(event->datalen)));
      EXPECT_EQ(event->timestamp, 1234);
    }
  }
  ASSERT_EQ(channels.size(), 6u);
  EXPECT_EQ(channels[0], kConfigChannel);
  EXPECT_EQ(channels[1], "UNIK_TEAM_MEAS");
}

std::string run(const std::string& command, int* status) {
  std::string output;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  char buf[512];
  while (pipe && fgets(buf, sizeof buf, pipe)) output += buf;
  const int rc = pipe ? pclose(pipe) : -1;
  *status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  return output;
}

TEST_F(LogTest, UnikReplayWritesTheBeliefOfTheLog) {
  std::string error;
  auto writer = DurableLogWriter::open(path_, config_, &auth_, false, nullptr, &error);
  auto robot = makeEstimator(config_.inference, config_.grid, config_.params);
  auto first12 = robot->clone();
  const auto all = measurements(36);
  for (size_t i = 0; i < all.size(); ++i) {
    robot->integrate(all[i].measurement);
    ASSERT_TRUE(writer->append(all[i], 1, &error));
    if (i + 1 == 12) first12 = robot->clone();
  }
  writer.reset();
  for (const auto& [until, expected] : {std::make_pair(std::string(), robot.get()),
                                        std::make_pair(std::string(" --until 12"), first12.get())}) {
    const std::string out = dir_ + "/replay" + (until.empty() ? "_all" : "_12");
    int status = 0;
    const std::string output = run(std::string(UNIK_REPLAY_EXE) + " --log " + path_ + until + " --out " + out, &status);
    ASSERT_EQ(status, 0) << output;
    std::ifstream csv(out + "/belief_final.csv");
    std::string line;
    std::getline(csv, line);
    EXPECT_EQ(line, "cell,mean,variance");
    const Eigen::VectorXd mean = expected->mean(), var = expected->varianceDiagonal();
    int rows = 0;
    while (std::getline(csv, line)) {
      int cell;
      double m, v;
      ASSERT_EQ(std::sscanf(line.c_str(), "%d,%lf,%lf", &cell, &m, &v), 3) << line;
      ASSERT_EQ(cell, rows);
      EXPECT_NEAR(m, mean[cell], 1e-9);
      EXPECT_NEAR(v, var[cell], 1e-9);
      ++rows;
    }
    EXPECT_EQ(rows, config_.grid.cellCount());
    struct stat st {};
    ASSERT_EQ(stat((out + "/belief.png").c_str(), &st), 0);
    EXPECT_GT(st.st_size, 100);
  }
  int status = 0;
  run(std::string(UNIK_REPLAY_EXE) + " --log " + path_, &status);
  EXPECT_EQ(status, 2) << "--out missing";
  const std::string bad = run(std::string(UNIK_REPLAY_EXE) + " --log " + path_ + " --until -3 --out " + dir_, &status);
  EXPECT_EQ(status, 2);
  EXPECT_NE(bad.find("usage"), std::string::npos);
  run(std::string(UNIK_REPLAY_EXE) + " --log " + dir_ + "/nope --out " + dir_, &status);
  EXPECT_EQ(status, 1);
}

// ---- LcmTransport on memq:// (in-process; multicast loops back) ----

TEST(LcmTransport, ReportsTheUpstreamLcmVersion) {
  const std::string info = lcmVersionInfo();
  EXPECT_EQ(info.rfind("1.5.3", 0), 0u) << info;
  EXPECT_NE(info.find(".deps/lcm/lib"), std::string::npos) << info;
  EXPECT_EQ(withReceiveBuffer("udpm://239.255.76.67:7667?ttl=1", 1 << 20),
            "udpm://239.255.76.67:7667?ttl=1&recv_buf_size=1048576");
  EXPECT_EQ(withReceiveBuffer("udpm://239.255.76.67:7667", 5), "udpm://239.255.76.67:7667?recv_buf_size=5");
  EXPECT_EQ(withReceiveBuffer("memq://", 5), "memq://");
}

TEST(LcmTransport, RefusesABadUrl) {
  const Authenticator auth(testing::testKey());
  TeamLink link(testing::linkParams(0, 2), auth);
  std::string error;
  EXPECT_FALSE(LcmTransport::create("nosuchprovider://x", &link, &error));
  EXPECT_NE(error.find("nosuchprovider://x"), std::string::npos);
}

TEST(LcmTransport, CarriesPacketsOverMemq) {
  const testing::Scene scene;
  const Authenticator auth(testing::testKey());
  TeamLink link(testing::linkParams(0, 2), auth);
  std::string error;
  auto transport = LcmTransport::create("memq://", &link, &error);
  ASSERT_TRUE(transport) << error;
  Rng rng(4);
  ASSERT_TRUE(link.offerOwn(scene.sense(0, 0, rng), 1, nullptr, &error));
  // A teammate's packet on the same memq bus.
  const TeamMeasurement peer{scene.sense(1, 0, rng), 1001, 2};
  ASSERT_TRUE(transport->publish("UNIK_TEAM_MEAS", testing::signedMeasurement(peer, auth)));
  transport->start(0.01);
  TeamMeasurement got;
  bool received = false;
  for (int i = 0; i < 200 && !(received && link.stats().own_echoes >= 2); ++i) {
    received = received || link.popPeerMeasurement(&got);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  transport->stop();
  ASSERT_TRUE(received);
  EXPECT_EQ(got.measurement.y, peer.measurement.y);
  const LinkStats s = link.stats();
  EXPECT_EQ(s.own_published, 1u);
  EXPECT_GE(s.own_echoes, 2u);  // own measurement and heartbeat looped back
  EXPECT_EQ(s.publish_failed, 0u);
}

}  // namespace
}  // namespace team
}  // namespace unik
