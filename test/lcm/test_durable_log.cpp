// Durable log: append/reload, damaged tails, config checks, LCM log
// compatibility, and unik_replay rebuilding the belief to 1e-9. Also the
// LCM transport on memq://.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <iterator>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <thread>

#include <lcm/eventlog.h>
#include <lcm/lcm-cpp.hpp>

#include "lcm_test_util.hpp"
#include "unik_search/lcm/durable_log.hpp"
#include "unik_search/lcm/lcm_transport.hpp"
#include "unik_search/lcm/operator_command.hpp"
#include "unik_search/core/operator_observation.hpp"

namespace unik::team {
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

  // A new log at path_ for `method` (the fixture's config), not synced.
  std::unique_ptr<DurableLogWriter> freshLog(InferenceMethod method) {
    std::remove(path_.c_str());
    config_.inference = method;
    std::string error;
    auto writer = DurableLogWriter::open(path_, config_, &auth_, false, nullptr, &error);
    EXPECT_TRUE(writer) << error;
    return writer;
  }

  // " --key K --mission M --roster R" for unik_replay: the fixture's team
  // key (or testKey(key_salt)), mission and roster, written to dir_.
  std::string replayKeyArgs(uint8_t key_salt = 0) {
    const std::string key = dir_ + "/team" + std::to_string(key_salt) + ".key", mission = dir_ + "/mission",
                      roster = dir_ + "/roster";
    const TeamKey team_key = testing::testKey(key_salt);
    std::ofstream(key) << toHex(team_key.bytes().data(), 32) << "\n";
    chmod(key.c_str(), 0600);
    Mission mission_1_2 = testing::testMission();  // a window of 1-2 us: the log's times are 1
    mission_1_2.not_before_utime = 1;
    mission_1_2.not_after_utime = 2;
    std::ofstream(mission) << mission_1_2.text();
    std::string error;
    std::remove(roster.c_str());
    EXPECT_TRUE(Roster::generate(roster, testing::testRoster(), testing::testKey(), testing::testMission(),
                                 testing::testAuthorityKey(), &error))
        << error;
    return " --key " + key + " --mission " + mission + " --roster " + roster;
  }

  testing::Scene scene_;
  Rng rng_{8};
  Authenticator auth_{testing::testKey(), testing::testMission(), testing::testRoster(), testing::testRobotKeys()};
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
    std::string error;
    auto writer = freshLog(method);
    ASSERT_TRUE(writer);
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

using testing::run;
std::vector<size_t> eventOffsets(const std::string& path);

// Appends events as lcm-logger would, bypassing the writer (a forger's view).
void appendRawEvents(const std::string& path, const std::vector<std::vector<uint8_t>>& packets,
                     std::string channel = defaultMeasurementChannel()) {
  lcm_eventlog_t* log = lcm_eventlog_create(path.c_str(), "a");
  ASSERT_NE(log, nullptr);
  for (const auto& p : packets) {
    lcm_eventlog_event_t event{};
    event.timestamp = 1;
    event.channellen = static_cast<int32_t>(channel.size());
    event.datalen = static_cast<int32_t>(p.size());
    event.channel = &channel[0];
    event.data = const_cast<uint8_t*>(p.data());
    ASSERT_EQ(lcm_eventlog_write_event(log, &event), 0);
  }
  lcm_eventlog_destroy(log);
}

TEST_F(LogTest, SkipsForgedEventsWhenAKeyIsGiven) {
  std::string error;
  const auto all = measurements(6);
  {
    auto writer = DurableLogWriter::open(path_, config_, &auth_, true, nullptr, &error);
    ASSERT_TRUE(writer) << error;
    for (size_t i = 0; i < 2; ++i) ASSERT_TRUE(writer->append(all[i], 1, &error));
  }
  const Authenticator forger(testing::testKey(3), testing::testMission(), testing::testRoster(), testing::testRobotKeys());
  std::vector<std::vector<uint8_t>> forged;
  for (size_t i = 2; i < 6; ++i) forged.push_back(testing::signedMeasurement(all[i], forger));
  appendRawEvents(path_, forged);
  LogContents log;
  ASSERT_TRUE(readDurableLog(path_, &auth_, &log, &error)) << error;
  EXPECT_EQ(log.measurements.size(), 2u);
  EXPECT_EQ(log.skipped, 4);
  EXPECT_EQ(log.chain_breaks, 3);  // inserted after the chain: the last one counts as a partial tail
  // Without the key the tags are not checked, but the chain still keeps the
  // inserted events out.
  ASSERT_TRUE(readDurableLog(path_, nullptr, &log, &error));
  EXPECT_EQ(log.measurements.size(), 2u);
  EXPECT_EQ(log.chain_breaks, 3);
}

// Finding 4: events are chained, so deleting or reordering whole events
// (each with its chain record) shows, and reopening salvages the rest.
TEST_F(LogTest, TheChainShowsDeletedAndReorderedEvents) {
  std::string error;
  const auto all = measurements(6);
  {
    auto writer = DurableLogWriter::open(path_, config_, &auth_, true, nullptr, &error);
    for (const auto& m : all) ASSERT_TRUE(writer->append(m, 1, &error));
  }
  std::ifstream in(path_, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  in.close();
  const std::vector<size_t> at = eventOffsets(path_);
  ASSERT_EQ(at.size(), 14u);  // config, then 7 (event, chain record) pairs
  auto pair = [&](int k) { return bytes.substr(at[2 + 2 * k], (k == 5 ? bytes.size() : at[4 + 2 * k]) - at[2 + 2 * k]); };
  const std::string head = bytes.substr(0, at[2]);
  const std::string deleted = head + pair(0) + pair(1) + pair(3) + pair(4) + pair(5);
  const std::string reordered = head + pair(0) + pair(2) + pair(1) + pair(3) + pair(4) + pair(5);
  for (const auto& [name, text] : {std::make_pair(std::string("deleted"), deleted), std::make_pair(std::string("reordered"), reordered)}) {
    const std::string path = dir_ + "/" + name + ".lcmlog";
    {
      std::ofstream out(path, std::ios::binary);
      out << text;
    }
    chmod(path.c_str(), 0600);
    LogContents log;
    ASSERT_TRUE(readDurableLog(path, &auth_, &log, &error)) << error;
    EXPECT_GE(log.chain_breaks, 1) << name;
    EXPECT_TRUE(log.damaged_inside) << name;
    std::string joined;
    for (const auto& w : log.warnings) joined += w + "\n";
    EXPECT_NE(joined.find("deleted, reordered or inserted"), std::string::npos) << joined;
    LogContents existing;
    ASSERT_TRUE(DurableLogWriter::open(path, config_, &auth_, true, &existing, &error)) << error;
    ASSERT_TRUE(readDurableLog(path, &auth_, &log, &error)) << error;
    EXPECT_EQ(log.chain_breaks, 0) << name << ": the salvaged log is chained afresh";
    EXPECT_EQ(log.measurements.size(), name == "deleted" ? 5u : 6u);
  }
}

// Finding 4: the config event is signed for the mission; a forged or
// foreign config refuses the whole log when read with the key.
TEST_F(LogTest, TheConfigEventIsSignedForTheMission) {
  std::string error;
  const Authenticator forger(testing::testKey(3), testing::testMission(), testing::testRoster(), testing::testRobotKeys());
  ASSERT_TRUE(DurableLogWriter::open(path_, config_, &forger, true, nullptr, &error)) << error;
  LogContents log;
  EXPECT_FALSE(readDurableLog(path_, &auth_, &log, &error));
  EXPECT_NE(error.find("config event does not verify"), std::string::npos) << error;
  const std::string other = dir_ + "/other_mission.lcmlog";
  const Authenticator last_month(testing::testKey(), testing::testMission(4), testing::testRoster(testing::testMission(4)), testing::testRobotKeys());
  ASSERT_TRUE(DurableLogWriter::open(other, config_, &last_month, true, nullptr, &error)) << error;
  EXPECT_FALSE(readDurableLog(other, &auth_, &log, &error));
  EXPECT_NE(error.find("another mission"), std::string::npos) << error;
  const std::string unsigned_log = dir_ + "/unsigned.lcmlog";
  ASSERT_TRUE(DurableLogWriter::open(unsigned_log, config_, nullptr, true, nullptr, &error)) << error;
  EXPECT_FALSE(readDurableLog(unsigned_log, &auth_, &log, &error));
}

// Finding 2/4: created 0600, owner-checked, never through a symlink.
TEST_F(LogTest, IsCreatedPrivateAndOpenedOnlyAsThisUsersRegularFile) {
  std::string error;
  ASSERT_TRUE(DurableLogWriter::open(path_, config_, &auth_, true, nullptr, &error)) << error;
  struct stat st {};
  ASSERT_EQ(stat(path_.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  ASSERT_EQ(chmod(path_.c_str(), 0644), 0);  // a log of an older build
  LogContents existing;
  ASSERT_TRUE(DurableLogWriter::open(path_, config_, &auth_, true, &existing, &error)) << error;
  ASSERT_EQ(stat(path_.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  ASSERT_FALSE(existing.warnings.empty());
  EXPECT_NE(existing.warnings[0].find("narrowed to 0600"), std::string::npos) << existing.warnings[0];
  const std::string link = dir_ + "/link.lcmlog";
  ASSERT_EQ(symlink(path_.c_str(), link.c_str()), 0);
  EXPECT_FALSE(DurableLogWriter::open(link, config_, &auth_, true, nullptr, &error));
  EXPECT_NE(error.find("symbolic link"), std::string::npos) << error;
  if (geteuid() == 0) {
    ASSERT_EQ(chown(path_.c_str(), 65534, 65534), 0);
    EXPECT_FALSE(DurableLogWriter::open(path_, config_, &auth_, true, nullptr, &error));
    EXPECT_NE(error.find("belongs to user 65534"), std::string::npos) << error;
  }
}

// Offsets of the LCM event sync words in a log file.
std::vector<size_t> eventOffsets(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<size_t> offsets;
  for (size_t at = bytes.find("\xED\xA1\xDA\x01"); at != std::string::npos; at = bytes.find("\xED\xA1\xDA\x01", at + 1)) {
    offsets.push_back(at);
  }
  return offsets;
}

// Finding 4: one corrupt header byte in the middle costs that event only:
// the file is moved aside and the intact, verified events are salvaged.
TEST_F(LogTest, DamageInsideIsMovedAsideAndTheIntactEventsAreSalvaged) {
  std::string error;
  const auto all = measurements(10);
  {
    auto writer = DurableLogWriter::open(path_, config_, &auth_, true, nullptr, &error);
    for (const auto& m : all) ASSERT_TRUE(writer->append(m, 1, &error));
  }
  const std::vector<size_t> offsets = eventOffsets(path_);
  ASSERT_EQ(offsets.size(), 22u);  // config and 10 measurements, each with its chain record
  {
    std::fstream f(path_, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(offsets[2 + 2 * 3] + 1));  // the sync word of measurement 3
    f.put('\x00');
  }
  LogContents existing;
  auto writer = DurableLogWriter::open(path_, config_, &auth_, true, &existing, &error);
  ASSERT_TRUE(writer) << error;
  ASSERT_EQ(existing.measurements.size(), 9u);
  EXPECT_EQ(existing.measurements[3].sender_utime, all[4].sender_utime);  // everything after it kept
  EXPECT_EQ(existing.measurements[8].sender_utime, all[9].sender_utime);
  std::string joined;
  for (const auto& w : existing.warnings) joined += w + "\n";
  EXPECT_NE(joined.find("moved aside to " + path_ + ".damaged-"), std::string::npos) << joined;
  EXPECT_NE(joined.find("9 intact, verified measurements salvaged"), std::string::npos) << joined;
  ASSERT_TRUE(writer->append(all[3], 1, &error));
  writer.reset();
  LogContents log;
  ASSERT_TRUE(readDurableLog(path_, &auth_, &log, &error)) << error;
  EXPECT_EQ(log.measurements.size(), 10u);
  EXPECT_TRUE(log.warnings.empty());
  int aside = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir_)) {
    aside += entry.path().string().find(".damaged-") != std::string::npos;
  }
  EXPECT_EQ(aside, 1);
}

// Finding 4: a forged config of a huge grid is refused, not allocated.
TEST_F(LogTest, RefusesAConfigBeyondTheGridLimit) {
  std::string error;
  EstimatorConfig huge = config_;
  huge.grid.width = 1024;
  huge.grid.height = 1024;
  huge.max_rows = 0;
  ASSERT_TRUE(DurableLogWriter::open(path_, huge, nullptr, true, nullptr, &error)) << error;
  LogContents log;
  EXPECT_FALSE(readDurableLog(path_, nullptr, &log, &error));
  EXPECT_NE(error.find("10000 cells"), std::string::npos) << error;
  int status = 0;
  const std::string output = run(std::string(UNIK_REPLAY_EXE) + " --log " + path_ + " --out " + dir_ + "/r", &status);
  EXPECT_EQ(status, 1) << output;
  EXPECT_NE(output.find("10000 cells"), std::string::npos) << output;
}

// Finding 4: unik_replay fails when it used less than the log holds.
TEST_F(LogTest, UnikReplayExitsNonZeroWhenEventsAreSkipped) {
  std::string error;
  {
    auto writer = DurableLogWriter::open(path_, config_, &auth_, true, nullptr, &error);
    for (const auto& m : measurements(3)) ASSERT_TRUE(writer->append(m, 1, &error));
  }
  const Authenticator forger(testing::testKey(3), testing::testMission(), testing::testRoster(), testing::testRobotKeys());
  appendRawEvents(path_, {testing::signedMeasurement(measurements(1)[0], forger)});
  int status = 0;
  // No end record (the writer did not close): --allow-truncated, so that the
  // skipped event decides the status.
  std::string output = run(std::string(UNIK_REPLAY_EXE) + " --log " + path_ + " --out " + dir_ + "/r" +
                               replayKeyArgs() + " --allow-truncated", &status);
  EXPECT_EQ(status, 3) << output;
  EXPECT_NE(output.find("1 measurement events skipped"), std::string::npos) << output;
  EXPECT_NE(output.find("bad_mac"), std::string::npos) << output;
  output = run(std::string(UNIK_REPLAY_EXE) + " --log " + path_ + " --out " + dir_ + "/r" + replayKeyArgs(1) +
                   " --allow-truncated", &status);
  EXPECT_EQ(status, 1) << output;  // was "integrated 0 of 0", exit 0
  EXPECT_NE(output.find("does not verify"), std::string::npos) << output;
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
    // Every event is signed for the mission, the config and chain records too.
    EXPECT_TRUE(auth_.verify(event->channel, static_cast<const uint8_t*>(event->data),
                             static_cast<size_t>(event->datalen)));
    if (event->channel == std::string("UNIK_TEAM_MEAS")) {
      EXPECT_EQ(event->timestamp, 1234);
    }
  }
  ASSERT_EQ(channels.size(), 12u);
  EXPECT_EQ(channels[0], kConfigChannel);
  EXPECT_EQ(channels[1], kChainChannel);
  EXPECT_EQ(channels[2], "UNIK_TEAM_MEAS");
}

// An operator's confirm/reject is logged like a measurement and rebuilt by
// every method exactly as the robot integrated it; unik_replay replays it.
TEST_F(LogTest, OperatorObservationsAreLoggedAndReplayed) {
  OperatorCommand reject;
  reject.kind = OperatorCommand::Kind::kReject;
  reject.sender_id = 2;
  reject.sequence = 9;
  reject.sender_utime = 7000;
  reject.confidence = 0.99;
  reject.cells = {47};
  OperatorCommand confirm = reject;
  confirm.kind = OperatorCommand::Kind::kConfirm;
  confirm.sequence = 10;
  confirm.cells = {5};  // no target there (targets 12, 47, 83)
  for (InferenceMethod method :
       {InferenceMethod::kUnik, InferenceMethod::kNats, InferenceMethod::kLu, InferenceMethod::kOccupancy}) {
    std::string error;
    auto writer = freshLog(method);
    ASSERT_TRUE(writer);
    auto robot = makeEstimator(method, config_.grid, config_.params);
    auto without = makeEstimator(method, config_.grid, config_.params);
    std::vector<TeamMeasurement> all = measurements(30);
    for (const TeamMeasurement& m : all) without->integrate(m.measurement);
    all.insert(all.begin() + 20, operatorObservationFor(reject, config_.robot_id));
    all.insert(all.begin() + 25, operatorObservationFor(confirm, config_.robot_id));
    for (const TeamMeasurement& m : all) {
      robot->integrate(m.measurement);
      ASSERT_TRUE(writer->append(m, 1, &error)) << error;
    }
    ASSERT_TRUE(writer->close(1, &error)) << error;
    writer.reset();
    LogContents log;
    ASSERT_TRUE(readDurableLog(path_, &auth_, &log, &error)) << error;
    ASSERT_EQ(log.measurements.size(), all.size()) << toString(method);
    EXPECT_TRUE(log.warnings.empty());
    const TeamMeasurement& logged = log.measurements[20];
    EXPECT_TRUE(isOperatorObservation(logged.measurement));
    EXPECT_EQ(logged.measurement.agent_id, config_.robot_id);
    EXPECT_EQ(logged.boot_epoch, kOperatorBootEpoch);
    EXPECT_EQ(logged.measurement.sequence, (uint64_t{2} << 40) | 9u);
    const auto rebuilt = rebuildEstimator(log);
    expectNear(rebuilt->mean(), robot->mean(), 1e-9);
    expectNear(rebuilt->varianceDiagonal(), robot->varianceDiagonal(), 1e-9);
    // The observations count: the confirmed cell's mean is higher than without them.
    EXPECT_GT(rebuilt->mean()[5], without->mean()[5] + 0.01) << toString(method);
  }
  int status = 0;
  const std::string out = dir_ + "/replay_operator";
  const std::string output = run(std::string(UNIK_REPLAY_EXE) + " --log " + path_ + " --out " + out, &status);
  ASSERT_EQ(status, 0) << output;
  std::ifstream csv(out + "/belief_final.csv");
  ASSERT_TRUE(csv.good());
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
  ASSERT_TRUE(writer->close(1, &error)) << error;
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

// ---- Issue 19 finding 4: logs that show their end and their writer ----

bool fileExists(const std::string& path) {
  struct stat st {};
  return stat(path.c_str(), &st) == 0;
}

void copyPrefix(const std::string& from, const std::string& to, size_t bytes) {
  std::ifstream in(from, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  text.resize(std::min(bytes, text.size()));
  std::ofstream(to, std::ios::binary) << text;
  chmod(to.c_str(), 0600);
}

// A log cut at an event boundary, or down to its config, has no end record:
// unik_replay says after which event it may be truncated and exits 4
// without writing anything, unless --allow-truncated (a warning, exit 0).
// The complete log (closed by its writer) replays with exit 0.
TEST_F(LogTest, UnikReplayRefusesALogWithoutItsEndRecord) {
  const std::string replay = UNIK_REPLAY_EXE;
  for (const bool signed_log : {true, false}) {
    SCOPED_TRACE(signed_log ? "signed" : "unsigned");
    std::string error;
    std::remove(path_.c_str());
    {
      auto writer = DurableLogWriter::open(path_, config_, signed_log ? &auth_ : nullptr, true, nullptr, &error);
      ASSERT_TRUE(writer) << error;
      for (const auto& m : measurements(8)) ASSERT_TRUE(writer->append(m, 1, &error)) << error;
      ASSERT_TRUE(writer->close(1, &error)) << error;
      EXPECT_FALSE(writer->append(measurements(1)[0], 1, &error)) << "appended after close";
    }
    const std::string keys = signed_log ? replayKeyArgs() : "";
    int status = 0;
    std::string output = run(replay + " --log " + path_ + " --out " + dir_ + "/whole" + keys, &status);
    EXPECT_EQ(status, 0) << output;
    EXPECT_NE(output.find("integrated 8 of 8"), std::string::npos) << output;
    if (signed_log) {
      EXPECT_NE(output.find("8 of 8 measurements covered by robot 1's signed end record"), std::string::npos)
          << output;
    }
    // Events: the config 0 and its chain record 1, then (measurement,
    // chain record) pairs 2k + 2, 2k + 3, the end record 18.
    const std::vector<size_t> at = eventOffsets(path_);
    ASSERT_EQ(at.size(), 19u);
    for (const auto& [kept_events, measurements_left] : {std::make_pair(14, 6), std::make_pair(2, 0)}) {
      const std::string cut = dir_ + "/cut" + std::to_string(kept_events) + ".lcmlog";
      copyPrefix(path_, cut, at[static_cast<size_t>(kept_events)]);
      const std::string out = dir_ + "/r" + std::to_string(kept_events) + (signed_log ? "s" : "u");
      const std::string message =
          "no end record: the log may be truncated after event " + std::to_string(kept_events - 1);
      output = run(replay + " --log " + cut + " --out " + out + keys, &status);
      EXPECT_EQ(status, 4) << output;  // was "6 of 6" / "0 of 0", exit 0
      EXPECT_NE(output.find(message), std::string::npos) << output;
      EXPECT_FALSE(fileExists(out + "/belief_final.csv"));
      output = run(replay + " --log " + cut + " --out " + out + keys + " --allow-truncated", &status);
      EXPECT_EQ(status, 0) << output;
      EXPECT_NE(output.find("warning: " + message), std::string::npos) << output;
      const std::string n = std::to_string(measurements_left);
      EXPECT_NE(output.find("integrated " + n + " of " + n + " measurements"), std::string::npos) << output;
      if (signed_log && measurements_left > 0) {
        EXPECT_NE(output.find(n + " after the last checkpoint are unverified"), std::string::npos) << output;
      }
      EXPECT_TRUE(fileExists(out + "/belief_final.csv"));
    }
  }
}

// A checkpoint every N chain records vouches for everything before it;
// what follows the last one is unverified. The robot's own restore after a
// crash takes its log without an end record; reopening a closed log cuts
// its end record, so only a log's final end counts.
TEST_F(LogTest, RecordsAfterTheLastCheckpointAreUnverified) {
  constexpr int kEvery = 4;
  std::string error;
  const auto all = measurements(13);
  {
    auto writer = DurableLogWriter::open(path_, config_, &auth_, true, nullptr, &error, kEvery);
    ASSERT_TRUE(writer) << error;
    for (int i = 0; i < 10; ++i) ASSERT_TRUE(writer->append(all[i], 1, &error)) << error;
  }  // a crash: no end record
  LogContents log;
  ASSERT_TRUE(readDurableLog(path_, &auth_, &log, &error)) << error;
  EXPECT_EQ(log.measurements.size(), 10u);
  EXPECT_EQ(log.checkpoints, 10 / kEvery);
  EXPECT_EQ(log.verified_measurements, 10 / kEvery * kEvery);  // 8: the last 2 unverified
  EXPECT_FALSE(log.ended);
  EXPECT_TRUE(log.warnings.empty()) << log.warnings.front();
  ASSERT_TRUE(readDurableLog(path_, nullptr, &log, &error)) << error;
  EXPECT_EQ(log.verified_measurements, 0) << "nothing is verified without the key";
  EXPECT_EQ(log.checkpoints, 2);
  {
    LogContents existing;
    auto writer = DurableLogWriter::open(path_, config_, &auth_, true, &existing, &error, kEvery);
    ASSERT_TRUE(writer) << error;  // the estimator's restore: no end record needed
    EXPECT_EQ(existing.measurements.size(), 10u);
    EXPECT_TRUE(existing.warnings.empty()) << existing.warnings.front();
    for (int i = 10; i < 12; ++i) ASSERT_TRUE(writer->append(all[i], 1, &error)) << error;
    ASSERT_TRUE(writer->close(1, &error)) << error;
  }
  ASSERT_TRUE(readDurableLog(path_, &auth_, &log, &error)) << error;
  EXPECT_EQ(log.measurements.size(), 12u);
  EXPECT_TRUE(log.ended);
  EXPECT_EQ(log.verified_measurements, 12);
  EXPECT_EQ(log.checkpoints, 4);  // after 4, 8 and 12 measurements, and the end
  {
    LogContents existing;
    auto writer = DurableLogWriter::open(path_, config_, &auth_, true, &existing, &error, kEvery);
    ASSERT_TRUE(writer) << error;
    EXPECT_EQ(existing.measurements.size(), 12u);
    ASSERT_TRUE(writer->append(all[12], 1, &error)) << error;
  }  // a crash after reopening a closed log
  ASSERT_TRUE(readDurableLog(path_, &auth_, &log, &error)) << error;
  EXPECT_EQ(log.measurements.size(), 13u);
  EXPECT_FALSE(log.ended) << "the earlier end record was cut when the log was reopened";
  EXPECT_EQ(log.verified_measurements, 12);
  EXPECT_EQ(log.checkpoints, 3);
  EXPECT_TRUE(log.warnings.empty()) << log.warnings.front();
  int status = 0;
  const std::string output = run(std::string(UNIK_REPLAY_EXE) + " --log " + path_ + " --out " + dir_ + "/r" +
                                     replayKeyArgs() + " --allow-truncated", &status);
  EXPECT_EQ(status, 0) << output;
  EXPECT_NE(output.find("12 of 13 measurements covered by robot 1's signed checkpoint"), std::string::npos) << output;
  EXPECT_NE(output.find("1 after the last checkpoint are unverified"), std::string::npos) << output;
}

// Robot 2, holding the mission key and its own key, rewrites robot 1's log
// (prior variance x50, robot 1's measurements dropped): the mission tags
// verify (as at fb3634e, where unik_replay --key took it with exit 0), but
// the config and checkpoints are not robot 1's signatures: refused, by
// unik_replay and by robot 1's own restore, naming robot 2.
TEST_F(LogTest, ALogRewrittenByAnotherRobotIsRefused) {
  std::string error;
  const auto all = measurements(9);  // robots 0, 1, 2, ...
  // Robot 2 signs as "robot 1" with its own key (a roster of its making,
  // tagged with the team key, lists its key for robot 1).
  Roster forged_roster = testing::testRoster();
  forged_roster.keys[1] = testing::testRobotKey(2).publicKey();
  const Authenticator robot2_as_1(testing::testKey(), testing::testMission(), forged_roster,
                                  {{1, testing::testRobotKey(2)}, {2, testing::testRobotKey(2)}});
  EstimatorConfig rewritten = config_;
  rewritten.params.unik.prior_variance *= 50;
  {
    auto writer = DurableLogWriter::open(path_, rewritten, &robot2_as_1, true, nullptr, &error, 2);
    ASSERT_TRUE(writer) << error;
    for (const auto& m : all) {
      if (m.measurement.agent_id == 2) {
        ASSERT_TRUE(writer->append(m, 1, &error)) << error;
      }
    }
    ASSERT_TRUE(writer->close(1, &error)) << error;
  }
  LogContents log;
  ASSERT_TRUE(readDurableLog(path_, &robot2_as_1, &log, &error)) << "the forger's own view: " << error;
  EXPECT_TRUE(log.ended);
  EXPECT_FALSE(readDurableLog(path_, &auth_, &log, &error));
  EXPECT_NE(error.find("is signed by robot 2's key, not by robot 1's"), std::string::npos) << error;
  int status = 0;
  const std::string output =
      run(std::string(UNIK_REPLAY_EXE) + " --log " + path_ + " --out " + dir_ + "/r" + replayKeyArgs(), &status);
  EXPECT_EQ(status, 1) << output;
  EXPECT_NE(output.find("signed by robot 2's key, not by robot 1's"), std::string::npos) << output;
  EXPECT_FALSE(fileExists(dir_ + "/r/belief_final.csv"));
  const Authenticator robot1(testing::testKey(), testing::testMission(), testing::testRoster(),
                             {{1, testing::testRobotKey(1)}});
  EXPECT_FALSE(DurableLogWriter::open(path_, rewritten, &robot1, true, nullptr, &error));
  EXPECT_NE(error.find("signed by robot 2's key"), std::string::npos) << error;
}

// An end record as durable_log.hpp documents it (kind 2), written here from
// that description, naming `writer` and chain record `index`, signed with
// signer's key of robot signer_id.
std::vector<uint8_t> handMadeEndRecord(int writer, int64_t index, const std::array<uint8_t, kChainHashBytes>& hash,
                                       const Authenticator& signer, int signer_id) {
  std::vector<uint8_t> r = {'U', 'N', 'I', 'K', 'C', 'K', 'P', '1', 2,
                            static_cast<uint8_t>(writer >> 8), static_cast<uint8_t>(writer)};
  for (int shift = 56; shift >= 0; shift -= 8) r.push_back(static_cast<uint8_t>(static_cast<uint64_t>(index) >> shift));
  r.insert(r.end(), hash.begin(), hash.end());
  const size_t signed_bytes = r.size();
  r.resize(signed_bytes + kSignatureBytes + kTagBytes);
  signer.signAs(signer_id, kCheckpointChannel, r.data(), signed_bytes, r.data() + signed_bytes);
  signer.sign(kCheckpointChannel, r.data(), r.size());
  return r;
}

// Cross-robot logs: an end record that robot 2 adds to robot 1's log (after
// a crash, to make a cut log look complete), naming robot 1 or itself, is
// refused; one that robot 1's key signed is taken (the record built here
// is the documented format). --robot refuses another robot's whole log.
TEST_F(LogTest, ACrossRobotLogIsRefused) {
  std::string error;
  {
    auto writer = DurableLogWriter::open(path_, config_, &auth_, true, nullptr, &error);
    ASSERT_TRUE(writer) << error;
    for (const auto& m : measurements(5)) ASSERT_TRUE(writer->append(m, 1, &error)) << error;
  }  // robot 1 crashed: no end record
  LogContents crashed;
  ASSERT_TRUE(readDurableLog(path_, &auth_, &crashed, &error)) << error;
  ASSERT_EQ(crashed.chain_index, 6);
  const Authenticator robot2(testing::testKey(), testing::testMission(), testing::testRoster(),
                             {{2, testing::testRobotKey(2)}});
  const std::string keys = replayKeyArgs();
  const struct {
    const char* name;
    int writer;
    const Authenticator* signer;
    int signer_id;
    int exit_status;
    const char* says;
  } cases[] = {
      {"robot1", 1, &auth_, 1, 0, "covered by robot 1's signed end record"},
      {"robot2_as_1", 1, &robot2, 2, 1, "is signed by robot 2's key, not by robot 1's"},
      {"robot2", 2, &robot2, 2, 1, "is robot 2's, in a log whose config names robot 1"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string path = dir_ + "/" + c.name + ".lcmlog";
    copyPrefix(path_, path, static_cast<size_t>(-1));
    appendRawEvents(path, {handMadeEndRecord(c.writer, crashed.chain_index - 1, crashed.chain_hash, *c.signer,
                                             c.signer_id)},
                    kCheckpointChannel);
    LogContents log;
    EXPECT_EQ(readDurableLog(path, &auth_, &log, &error), c.exit_status == 0) << error;
    if (c.exit_status == 0) {
      EXPECT_TRUE(log.ended);
    } else {
      EXPECT_NE(error.find(c.says), std::string::npos) << error;
    }
    int status = 0;
    const std::string output =
        run(std::string(UNIK_REPLAY_EXE) + " --log " + path + " --out " + dir_ + "/r_" + c.name + keys, &status);
    EXPECT_EQ(status, c.exit_status) << output;
    EXPECT_NE(output.find(c.says), std::string::npos) << output;
  }
  int status = 0;
  const std::string output = run(std::string(UNIK_REPLAY_EXE) + " --log " + dir_ + "/robot1.lcmlog --out " + dir_ +
                                     "/r_other" + keys + " --robot 2", &status);
  EXPECT_EQ(status, 1) << output;
  EXPECT_NE(output.find("is robot 1's log"), std::string::npos) << output;
  EXPECT_NE(output.find("not robot 2's: refused"), std::string::npos) << output;
}

// A log of the previous format (estimator_config_t version 3: no writer's
// signature, no checkpoints or end record) is refused by unik_replay and
// by the robot's own restore, saying how to go on; the file is left as it is.
TEST_F(LogTest, ALogOfThePreviousFormatIsRefusedSayingWhatToDo) {
  std::string error;
  {
    auto writer = DurableLogWriter::open(path_, config_, &auth_, true, nullptr, &error);
    ASSERT_TRUE(writer) << error;
    for (const auto& m : measurements(3)) ASSERT_TRUE(writer->append(m, 1, &error)) << error;
    ASSERT_TRUE(writer->close(1, &error)) << error;
  }
  // The version 3 fingerprint (lcm-gen's hash of the type before issue 19)
  // where the config's begins: the config data follows the 28-byte event
  // header and the channel name.
  const int64_t v3_fingerprint = 5473084404113090861;
  {
    std::fstream f(path_, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(28 + std::strlen(kConfigChannel)));
    for (int shift = 56; shift >= 0; shift -= 8) f.put(static_cast<char>(static_cast<uint64_t>(v3_fingerprint) >> shift));
  }
  struct stat before {};
  ASSERT_EQ(stat(path_.c_str(), &before), 0);
  LogContents log;
  for (const Authenticator* auth : {static_cast<const Authenticator*>(&auth_), static_cast<const Authenticator*>(nullptr)}) {
    EXPECT_FALSE(readDurableLog(path_, auth, &log, &error));
    EXPECT_NE(error.find("a log of an earlier build"), std::string::npos) << error;
    EXPECT_NE(error.find("version 3 (no robot signature)"), std::string::npos) << error;
    EXPECT_NE(error.find("Move it aside"), std::string::npos) << error;
  }
  int status = 0;
  const std::string output =
      run(std::string(UNIK_REPLAY_EXE) + " --log " + path_ + " --out " + dir_ + "/r" + replayKeyArgs(), &status);
  EXPECT_EQ(status, 1) << output;
  EXPECT_NE(output.find("a log of an earlier build"), std::string::npos) << output;
  EXPECT_FALSE(DurableLogWriter::open(path_, config_, &auth_, true, nullptr, &error)) << "never silently accepted";
  EXPECT_NE(error.find("a log of an earlier build"), std::string::npos) << error;
  struct stat after {};
  ASSERT_EQ(stat(path_.c_str(), &after), 0);
  EXPECT_EQ(after.st_size, before.st_size);
}

// ---- LcmTransport on memq:// (in-process; multicast loops back) ----

// Robot 1's log as its estimator keeps it in the field: its own
// measurements signed with its own key; teammates' as the very packets
// their robots signed (it cannot sign for them). Reading it back and
// restoring a bridge from it verify every signature; the bytes are unchanged.
TEST_F(LogTest, KeepsTeammatesMeasurementsAsTheirRobotsSignedThem) {
  const Authenticator robot1(testing::testKey(), testing::testMission(), testing::testRoster(),
                             {{1, testing::testRobotKey(1)}});
  const auto all = measurements(6);  // robots 0, 1, 2, 0, 1, 2
  std::vector<std::vector<uint8_t>> expected;
  std::string error;
  {
    auto writer = DurableLogWriter::open(path_, config_, &robot1, true, nullptr, &error);
    ASSERT_TRUE(writer) << error;
    for (const TeamMeasurement& m : all) {
      if (m.measurement.agent_id == 1) {
        ASSERT_TRUE(writer->append(m, 1, &error)) << error;
        expected.push_back(testing::signedMeasurement(m, robot1));
      } else {
        EXPECT_FALSE(writer->append(m, 1, &error)) << "robot 1 cannot sign robot " << m.measurement.agent_id;
        EXPECT_NE(error.find("no secret key"), std::string::npos) << error;
        const auto packet = testing::signedMeasurement(m, auth_);  // as its own robot signed it
        ASSERT_TRUE(writer->appendSigned(packet, 1, &error)) << error;
        expected.push_back(packet);
      }
    }
    // A packet that does not verify is not logged.
    auto forged = testing::signedMeasurement(all[0], auth_);
    forged[forged.size() - kTagBytes - 5] ^= 1;
    EXPECT_FALSE(writer->appendSigned(forged, 1, &error));
    EXPECT_NE(error.find("does not verify"), std::string::npos) << error;
  }
  LogContents log;
  ASSERT_TRUE(readDurableLog(path_, &robot1, &log, &error)) << error;
  EXPECT_EQ(log.skipped, 0) << (log.warnings.empty() ? "" : log.warnings.front());
  EXPECT_EQ(log.packets, expected);
  // A bridge of robot 1 (its own key only) restores all of them.
  TeamLink link(testing::linkParams(1, 3), robot1);
  for (const auto& packet : log.packets) EXPECT_TRUE(link.restore(packet, &error)) << error;
  EXPECT_EQ(link.stats().stored, 6u);
}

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
  const Authenticator auth(testing::testKey(), testing::testMission(), testing::testRoster(), testing::testRobotKeys());
  TeamLink link(testing::linkParams(0, 2), auth);
  std::string error;
  EXPECT_FALSE(LcmTransport::create("nosuchprovider://x", &link, &error));
  EXPECT_NE(error.find("nosuchprovider://x"), std::string::npos);
}

TEST(LcmTransport, CarriesPacketsOverMemq) {
  const testing::Scene scene;
  const Authenticator auth(testing::testKey(), testing::testMission(), testing::testRoster(), testing::testRobotKeys());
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
}  // namespace unik::team
