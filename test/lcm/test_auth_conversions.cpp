// Team key files, the MAC, conversions and the sequence sets.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <set>

#include <unik_lcm/estimator_config_t.hpp>
#include <unik_lcm/measurement_t.hpp>

#include "lcm_test_util.hpp"
#include "unik_search/lcm/boot_epoch.hpp"
#include "unik_search/lcm/conversions.hpp"
#include "unik_search/lcm/sequence_set.hpp"

namespace unik::team {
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
}

// Finding 6: one exact format, no raw bytes, no passphrase, no extra line.
TEST(TeamKeyFile, AcceptsOnlySixtyFourHexDigitsAndOneOptionalNewline) {
  TempDir dir;
  TeamKey key;
  std::string error;
  const std::string hex = "0123456789abcdef0123456789abcdef0123456789abcdef0123456789abcdef";
  writeFile(dir.file("bare.key"), hex, 0600);
  EXPECT_TRUE(TeamKey::load(dir.file("bare.key"), &key, &error)) << error;
  for (const auto& [name, text] : std::vector<std::pair<std::string, std::string>>{
           {"raw.key", std::string(32, '\x07')},
           {"zeros_newline.key", std::string(31, '0') + "\n"},
           {"passphrase.key", "correct horse battery staple 123"},
           {"two_newlines.key", hex + "\n\n"},
           {"crlf.key", hex + "\r\n"},
           {"space.key", hex + " "},
           {"second_line.key", hex + "\n" + hex + "\n"}}) {
    writeFile(dir.file(name), text, 0600);
    EXPECT_FALSE(TeamKey::load(dir.file(name), &key, &error)) << name;
    EXPECT_NE(error.find(dir.file(name)), std::string::npos) << error;
    EXPECT_NE(error.find("64 hex digits"), std::string::npos) << name << ": " << error;
  }
}

// Finding 6: checked on the descriptor that is read, a symlink never followed.
TEST(TeamKeyFile, RefusesSymlinksFifosAndOtherUsersFiles) {
  TempDir dir;
  TeamKey key;
  std::string error;
  writeFile(dir.file("real.key"), std::string(64, 'b') + "\n", 0600);
  ASSERT_EQ(symlink(dir.file("real.key").c_str(), dir.file("link.key").c_str()), 0);
  EXPECT_FALSE(TeamKey::load(dir.file("link.key"), &key, &error));
  EXPECT_NE(error.find("symbolic link"), std::string::npos) << error;
  ASSERT_EQ(mkfifo(dir.file("fifo.key").c_str(), 0600), 0);
  EXPECT_FALSE(TeamKey::load(dir.file("fifo.key"), &key, &error));  // and does not hang
  EXPECT_NE(error.find("not a regular file"), std::string::npos) << error;
  if (geteuid() == 0) {  // only root can give a file away
    writeFile(dir.file("theirs.key"), std::string(64, 'b') + "\n", 0600);
    ASSERT_EQ(chown(dir.file("theirs.key").c_str(), 65534, 65534), 0);
    EXPECT_FALSE(TeamKey::load(dir.file("theirs.key"), &key, &error));
    EXPECT_NE(error.find("belongs to user 65534"), std::string::npos) << error;
  }
}

// Finding 5: epochs come from a persisted counter, not the wall clock:
// every start is newer than the last, whatever the clock says.
TEST(BootEpoch, EveryStartIsNewerAndTwoStartsNeverShareAnEpoch) {
  TempDir dir;
  std::string error;
  int64_t previous = 0;
  std::set<int64_t> seen;
  for (int start = 0; start < 20; ++start) {
    int64_t epoch = 0;
    ASSERT_TRUE(nextBootEpoch(dir.file("counter"), &epoch, &error)) << error;
    EXPECT_GT(epoch, previous);
    EXPECT_EQ(epoch >> kBootNonceBits, start + 1);
    seen.insert(epoch);
    previous = epoch;
  }
  EXPECT_EQ(seen.size(), 20u);
  struct stat st {};
  ASSERT_EQ(stat(dir.file("counter").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  writeFile(dir.file("damaged"), "unik-boot-counter-v1 x\n", 0600);
  int64_t epoch = 0;
  EXPECT_FALSE(nextBootEpoch(dir.file("damaged"), &epoch, &error));
  EXPECT_NE(error.find("damaged"), std::string::npos) << error;
  // A teammate that heard epoch N accepts the heartbeats of epoch N + 1.
  const Authenticator auth(testing::testKey(), testing::testMission(), testing::testRoster(), testing::testRobotKeys());
  TeamLink listener(testing::linkParams(0, 2), auth);
  for (int boot = 0; boot < 2; ++boot) {
    ASSERT_TRUE(nextBootEpoch(dir.file("robot1"), &epoch, &error)) << error;
    TeamLinkParams params = testing::linkParams(1, 2);
    params.boot_epoch = epoch;
    TeamLink robot(params, auth);
    struct Sink : PacketSink {
      std::vector<std::pair<std::string, std::vector<uint8_t>>> out;
      bool publish(const std::string& c, const std::vector<uint8_t>& b) override {
        out.emplace_back(c, b);
        return true;
      }
    } sink;
    robot.tick(1000, sink);  // the same (stepped back) clock both times
    for (const auto& [c, b] : sink.out) listener.onPacket(c, b.data(), b.size(), 1000);
  }
  EXPECT_EQ(listener.stats().peers.at(1).heartbeats, 2u);
  EXPECT_EQ(listener.stats().peers.at(1).rejected.count("replayed"), 0u);
}

// Issue 19 finding 3: the default counter file lies under $ROS_HOME or
// $HOME/.ros, never under /tmp (cleared at a reboot, so the counter would
// restart at 1 and teammates refuse the robot as a replay); with neither
// set, the bridge refuses to start naming the parameter.
TEST(BootEpoch, TheDefaultCounterFileIsNeverUnderTmp) {
  const std::string parameter = "parameter /robot_1/lcm_bridge/bridge/boot_counter_file";
  std::string path, error;
  ASSERT_TRUE(defaultBootCounterFile("/srv/ros", "/home/r", "robot_1_boot_counter", parameter, &path, &error));
  EXPECT_EQ(path, "/srv/ros/unik_search/robot_1_boot_counter");
  ASSERT_TRUE(defaultBootCounterFile(nullptr, "/home/r", "robot_1_boot_counter", parameter, &path, &error));
  EXPECT_EQ(path, "/home/r/.ros/unik_search/robot_1_boot_counter");
  ASSERT_TRUE(defaultBootCounterFile("", "/home/r", "observer_boot_counter", parameter, &path, &error));
  EXPECT_EQ(path, "/home/r/.ros/unik_search/observer_boot_counter");
  for (const char* home : {static_cast<const char*>(nullptr), ""}) {
    path.clear();
    EXPECT_FALSE(defaultBootCounterFile(nullptr, home, "robot_1_boot_counter", parameter, &path, &error));
    EXPECT_EQ(path, "");
    EXPECT_NE(error.find(parameter + " is not set"), std::string::npos) << error;
    EXPECT_NE(error.find("$HOME"), std::string::npos) << error;
  }
}

// Finding 1: a mission file has one exact format and a sane window; issue
// 19: it names the mission authority, and a v1 mission (none) is refused
// saying how to make a new one.
TEST(MissionFile, GeneratedMissionLoadsAndBadOnesAreRefused) {
  TempDir dir;
  std::string error;
  const PublicKey authority = testing::testAuthorityKey().publicKey();
  const Mission fresh = Mission::fresh(1700000000000000, 3600.0, authority);
  ASSERT_TRUE(Mission::generate(dir.file("m"), fresh, &error)) << error;
  EXPECT_FALSE(Mission::generate(dir.file("m"), fresh, &error));  // never overwritten
  Mission loaded;
  ASSERT_TRUE(Mission::load(dir.file("m"), &loaded, &error)) << error;
  EXPECT_EQ(loaded.id, fresh.id);
  EXPECT_EQ(loaded.authority, authority);
  EXPECT_EQ(loaded.not_after_utime, 1700000000000000 + 3600 * 1000000LL);
  EXPECT_TRUE(loaded.contains(1700000000000000));
  EXPECT_FALSE(loaded.contains(1700000000000000 + 3601 * 1000000LL));
  EXPECT_NE(Mission::fresh(1, 1.0, authority).id, Mission::fresh(1, 1.0, authority).id);  // random
  const std::string id(32, 'a'), key = " " + toHex(authority.data(), authority.size());
  for (const std::string& text :
       {"unik-mission-v2 " + id + " 10" + key + "\n", "unik-mission-v2 " + id + " 10 5" + key + "\n",
        "unik-mission-v2 " + id.substr(1) + " 1 5" + key + "\n", "unik-mission-v3 " + id + " 1 5" + key + "\n",
        "unik-mission-v2 " + std::string(32, '0') + " 1 5" + key + "\n", "unik-mission-v2 " + id + " 1 5" + key + " 7\n",
        "unik-mission-v2 " + id + " 1 5" + key + "\nmore\n", "unik-mission-v2 " + id + " 1 5\n",
        "unik-mission-v2 " + id + " 1 5 " + std::string(64, '0') + "\n"}) {
    writeFile(dir.file("bad"), text, 0600);
    EXPECT_FALSE(Mission::load(dir.file("bad"), &loaded, &error)) << text;
  }
  writeFile(dir.file("old"), "unik-mission-v1 " + id + " 1 5\n", 0600);
  EXPECT_FALSE(Mission::load(dir.file("old"), &loaded, &error));
  EXPECT_NE(error.find("of an earlier build"), std::string::npos) << error;
  EXPECT_NE(error.find("unik_keygen mission FILE --authority"), std::string::npos) << error;
  writeFile(dir.file("writable"), "unik-mission-v2 " + id + " 1 5" + key + "\n", 0666);
  EXPECT_FALSE(Mission::load(dir.file("writable"), &loaded, &error));
  EXPECT_NE(error.find("writable by group or others"), std::string::npos) << error;
}

// Finding 1: the same team key signs differently in every mission.
TEST(RobotKeyFile, GeneratedKeyPairLoadsWithTheTeamKeysChecks) {
  TempDir dir;
  std::string error;
  ASSERT_TRUE(RobotKey::generate(dir.file("robot_1.key"), dir.file("robot_1.key.pub"), &error)) << error;
  struct stat st {};
  ASSERT_EQ(stat(dir.file("robot_1.key").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  RobotKey key;
  PublicKey pub{};
  ASSERT_TRUE(RobotKey::load(dir.file("robot_1.key"), &key, &error)) << error;
  ASSERT_TRUE(RobotKey::loadPublic(dir.file("robot_1.key.pub"), &pub, &error)) << error;
  EXPECT_EQ(key.publicKey(), pub);
  EXPECT_FALSE(RobotKey::generate(dir.file("robot_1.key"), dir.file("other.pub"), &error)) << "never overwrites";
  // The same strict format and permission checks as the team key (one reader).
  chmod(dir.file("robot_1.key").c_str(), 0644);
  EXPECT_FALSE(RobotKey::load(dir.file("robot_1.key"), &key, &error));
  EXPECT_NE(error.find("chmod 600"), std::string::npos) << error;
  EXPECT_NE(error.find("robot key file"), std::string::npos) << error;
  writeFile(dir.file("pass"), "correct horse battery staple\n", 0600);
  EXPECT_FALSE(RobotKey::load(dir.file("pass"), &key, &error));
  EXPECT_NE(error.find("64 hex digits"), std::string::npos) << error;
  // The secret key file given as a public key (it would be copied to every robot): refused.
  EXPECT_FALSE(RobotKey::loadPublic(dir.file("robot_1.key"), &pub, &error));
  EXPECT_NE(error.find("is it the secret key"), std::string::npos) << error;
  ASSERT_EQ(symlink(dir.file("robot_1.key.pub").c_str(), dir.file("link.pub").c_str()), 0);
  EXPECT_FALSE(RobotKey::loadPublic(dir.file("link.pub"), &pub, &error));
  EXPECT_NE(error.find("symbolic link"), std::string::npos) << error;
}

// The roster is refused (with the reason) unless it is this mission's and
// tagged with this team key, in the one format.
TEST(RosterFile, RefusesUnsignedOtherTeamKeysAndOtherMissionsRosters) {
  TempDir dir;
  std::string error;
  const Roster roster = testing::testRoster();
  const Mission mission = testing::testMission();
  ASSERT_TRUE(Roster::generate(dir.file("roster"), roster, testing::testKey(), mission, testing::testAuthorityKey(), &error)) << error;
  Roster loaded;
  ASSERT_TRUE(Roster::load(dir.file("roster"), testing::testKey(), mission, &loaded, &error)) << error;
  EXPECT_EQ(loaded.keys, roster.keys);
  EXPECT_EQ(loaded.mission_id, mission.id);

  EXPECT_FALSE(Roster::load(dir.file("roster"), testing::testKey(9), mission, &loaded, &error));
  EXPECT_NE(error.find("does not verify with this team key"), std::string::npos) << error;
  // Another mission's roster, made with the same team key.
  const Mission other = testing::testMission(3);
  ASSERT_TRUE(Roster::generate(dir.file("other"), testing::testRoster(other), testing::testKey(), other, testing::testAuthorityKey(), &error));
  EXPECT_FALSE(Roster::load(dir.file("other"), testing::testKey(), mission, &loaded, &error));
  EXPECT_NE(error.find("roster of mission " + other.idHex()), std::string::npos) << error;
  // Its text with this mission's id put in: the tag is bound to the mission.
  std::string text = testing::testRoster(other).text(testing::testKey(), other, testing::testAuthorityKey());
  text.replace(text.find(other.idHex()), 32, mission.idHex());
  EXPECT_FALSE(Roster::parse(text, "edited", testing::testKey(), mission, &loaded, &error));
  EXPECT_NE(error.find("does not verify"), std::string::npos) << error;

  const std::string good = roster.text(testing::testKey(), mission, testing::testAuthorityKey());
  const std::string unsigned_text = good.substr(0, good.rfind("tag "));
  EXPECT_FALSE(Roster::parse(unsigned_text, "unsigned", testing::testKey(), mission, &loaded, &error));
  EXPECT_NE(error.find("not signed by the mission authority"), std::string::npos) << error;
  // Signed, but without the team key's tag line.
  std::string untagged = good;
  untagged.erase(good.rfind("tag "), good.rfind("signature ") - good.rfind("tag "));
  EXPECT_FALSE(Roster::parse(untagged, "untagged", testing::testKey(), mission, &loaded, &error));
  EXPECT_NE(error.find("unsigned roster refused"), std::string::npos) << error;
  // One key swapped for another robot's: the tag no longer verifies.
  std::string swapped = good;
  const std::string key1 = swapped.substr(swapped.find("robot 1 ") + 8, 64);
  const std::string key2 = swapped.substr(swapped.find("robot 2 ") + 8, 64);
  swapped.replace(swapped.find("robot 1 ") + 8, 64, key2);
  swapped.replace(swapped.find("robot 2 ") + 8, 64, key1);
  EXPECT_FALSE(Roster::parse(swapped, "swapped", testing::testKey(), mission, &loaded, &error));
  EXPECT_NE(error.find("does not verify"), std::string::npos) << error;
  // A roster that lists one key twice is refused even when properly tagged.
  Roster twice = roster;
  twice.keys[3] = twice.keys[4];
  EXPECT_FALSE(Roster::parse(twice.text(testing::testKey(), mission, testing::testAuthorityKey()), "twice", testing::testKey(), mission,
                             &loaded, &error));
  EXPECT_NE(error.find("needs its own key"), std::string::npos) << error;
  writeFile(dir.file("writable"), good, 0666);
  EXPECT_FALSE(Roster::load(dir.file("writable"), testing::testKey(), mission, &loaded, &error));
  EXPECT_NE(error.find("writable by group or others"), std::string::npos) << error;
  EXPECT_FALSE(Roster::load(dir.file("missing"), testing::testKey(), mission, &loaded, &error));
  EXPECT_NE(error.find("roster file"), std::string::npos) << error;
}

TEST(Authenticator, TeamPacketsVerifyOnlyUnderTheirRobotsKey) {
  const Authenticator signer(testing::testKey(), testing::testMission(), testing::testRoster(),
                             {{3, testing::testRobotKey(3)}});
  std::vector<uint8_t> packet(200, 7);
  packet[kRobotIdOffset] = 0;
  packet[kRobotIdOffset + 1] = 3;
  packet[kReceiverCountOffset] = packet[kReceiverCountOffset + 1] = 0;  // no receiver MACs: the signature decides
  signer.signTeamPacket("UNIK_TEAM_MEAS", packet.data(), packet.size());
  RejectReason reason = RejectReason::kTooShort;
  EXPECT_TRUE(signer.verifyTeamPacket("UNIK_TEAM_MEAS", packet.data(), packet.size(), &reason));
  // Every byte before the signature, and the signature, are covered by both.
  for (size_t i = 0; i + kTagBytes < packet.size(); ++i) {
    auto tampered = packet;
    tampered[i] ^= 1;
    signer.sign("UNIK_TEAM_MEAS", tampered.data(), tampered.size());  // an insider re-tags it
    EXPECT_FALSE(signer.verifyTeamPacket("UNIK_TEAM_MEAS", tampered.data(), tampered.size(), &reason)) << i;
    EXPECT_TRUE(reason == RejectReason::kBadSignature || reason == RejectReason::kNotInRoster ||
                reason == RejectReason::kBadLength)  // num_receivers changed
        << i << " " << toString(reason);
  }
  EXPECT_FALSE(signer.verifyTeamPacket("UNIK_TEAM_REQUEST", packet.data(), packet.size(), &reason));
  EXPECT_EQ(reason, RejectReason::kBadMac);
  // A MAC-only authenticator (no roster) accepts no team packet.
  const Authenticator mac_only(testing::testKey(), testing::testMission());
  EXPECT_FALSE(mac_only.verifyTeamPacket("UNIK_TEAM_MEAS", packet.data(), packet.size(), &reason));
  EXPECT_EQ(reason, RejectReason::kNotInRoster);
  EXPECT_THROW(mac_only.signTeamPacket("UNIK_TEAM_MEAS", packet.data(), packet.size()), std::invalid_argument);
}

// A team packet of robot 3 with receiver MACs for robots 1 and 5: each
// checks its own entry with its own key (k_31 == k_13), which covers every
// byte before the MACs (signature included); the entry is bound to the
// direction, the mission and the roster's keys; robot 0 can make neither.
TEST(Authenticator, ReceiverMacsVerifyUnderThePairwiseKeyOfSenderAndReceiver) {
  const auto own = [](int robot, const Mission& mission, const Roster& roster) {
    return std::make_unique<Authenticator>(testing::testKey(), mission, roster,
                                           std::map<int, RobotKey>{{robot, testing::testRobotKey(robot)}});
  };
  const Mission mission = testing::testMission();
  const auto a3 = own(3, mission, testing::testRoster()), a1 = own(1, mission, testing::testRoster()),
             a5 = own(5, mission, testing::testRoster()), a0 = own(0, mission, testing::testRoster());
  EXPECT_EQ(a3->receiversOf(3), (std::vector<int>{0, 1, 2, 4, 5, 6, 7}));
  EXPECT_TRUE(a3->receiversOf(1).empty()) << "robot 3 cannot send as robot 1";
  std::vector<uint8_t> packet(200 + 2 * kReceiverEntryBytes, 7);
  packet[kRobotIdOffset] = 0;
  packet[kRobotIdOffset + 1] = 3;
  packet[kReceiverCountOffset] = 0;
  packet[kReceiverCountOffset + 1] = 2;
  TeamTrailer trailer;
  ASSERT_TRUE(teamTrailer(packet.data(), packet.size(), &trailer));
  const size_t entry1 = trailer.receivers, entry5 = trailer.receivers + kReceiverEntryBytes;
  packet[entry1] = 0;
  packet[entry1 + 1] = 1;
  packet[entry5] = 0;
  packet[entry5 + 1] = 5;
  a3->signTeamPacket("UNIK_TEAM_MEAS", packet.data(), packet.size());
  RejectReason reason = RejectReason::kTooShort;
  Authenticator::SenderCheck how = Authenticator::SenderCheck::kSignature;
  for (const auto& [auth, robot] : {std::make_pair(a1.get(), 1), std::make_pair(a5.get(), 5)}) {
    EXPECT_TRUE(auth->verifyTeamPacket("UNIK_TEAM_MEAS", packet.data(), packet.size(), &reason, robot)) << robot;
    EXPECT_TRUE(auth->verifySender("UNIK_TEAM_MEAS", packet.data(), packet.size(), robot, &reason, &how));
    EXPECT_EQ(how, Authenticator::SenderCheck::kReceiverMac) << robot;
  }
  // Robot 0 has no entry: the signature. As nobody (-1): the signature too.
  EXPECT_TRUE(a0->verifySender("UNIK_TEAM_MEAS", packet.data(), packet.size(), 0, &reason, &how));
  EXPECT_EQ(how, Authenticator::SenderCheck::kSignature);
  EXPECT_TRUE(a1->verifySender("UNIK_TEAM_MEAS", packet.data(), packet.size(), -1, &reason, &how));
  EXPECT_EQ(how, Authenticator::SenderCheck::kSignature);
  uint8_t mac[kReceiverMacBytes], reverse[kReceiverMacBytes];
  EXPECT_FALSE(a0->receiverMac("UNIK_TEAM_MEAS", packet.data(), packet.size(), 3, 1, mac)) << "k_13 is not robot 0's";
  ASSERT_TRUE(a1->receiverMac("UNIK_TEAM_MEAS", packet.data(), packet.size(), 3, 1, mac));
  EXPECT_EQ(std::memcmp(mac, &packet[entry1 + 2], sizeof mac), 0) << "robot 1 derives robot 3's k_31";
  ASSERT_TRUE(a1->receiverMac("UNIK_TEAM_MEAS", packet.data(), packet.size(), 1, 3, reverse));
  EXPECT_NE(std::memcmp(mac, reverse, sizeof mac), 0) << "the entry names its direction";
  // Every byte before the MACs (signature included) is covered; a change of
  // robot 5's entry concerns robot 5 only; re-tagged, as an insider would.
  const Authenticator mac_only(testing::testKey(), mission);
  for (size_t i = 0; i < trailer.receivers; ++i) {
    if (i == kRobotIdOffset || i == kRobotIdOffset + 1 || i == kReceiverCountOffset ||
        i == kReceiverCountOffset + 1) {
      continue;  // another sender or count: checked below and in test_packet
    }
    auto tampered = packet;
    tampered[i] ^= 1;
    mac_only.sign("UNIK_TEAM_MEAS", tampered.data(), tampered.size());
    EXPECT_FALSE(a1->verifyTeamPacket("UNIK_TEAM_MEAS", tampered.data(), tampered.size(), &reason, 1)) << i;
    EXPECT_EQ(reason, RejectReason::kBadReceiverMac) << i;
  }
  auto other_entry = packet;
  other_entry[entry5 + 9] ^= 1;
  mac_only.sign("UNIK_TEAM_MEAS", other_entry.data(), other_entry.size());
  EXPECT_TRUE(a1->verifyTeamPacket("UNIK_TEAM_MEAS", other_entry.data(), other_entry.size(), &reason, 1));
  EXPECT_FALSE(a5->verifyTeamPacket("UNIK_TEAM_MEAS", other_entry.data(), other_entry.size(), &reason, 5));
  EXPECT_EQ(reason, RejectReason::kBadReceiverMac);
  // Bound to the roster's keys: robot 1 with a roster that lists another key for robot 3.
  Roster other_key = testing::testRoster();
  other_key.keys[3] = testing::testRobotKey(3, 50).publicKey();
  EXPECT_FALSE(own(1, mission, other_key)->verifySender("UNIK_TEAM_MEAS", packet.data(), packet.size(), 1, &reason));
  EXPECT_EQ(reason, RejectReason::kBadReceiverMac);
  // ... and to the mission: the same robots and keys in another mission.
  const Mission other_mission = testing::testMission(7);
  EXPECT_FALSE(own(1, other_mission, testing::testRoster(other_mission))
                   ->verifySender("UNIK_TEAM_MEAS", packet.data(), packet.size(), 1, &reason));
  EXPECT_EQ(reason, RejectReason::kBadReceiverMac);
  // A listed receiver without a pairwise key (not in the roster) cannot be signed for.
  auto stranger = packet;
  stranger[entry5 + 1] = 99;
  EXPECT_THROW(a3->signTeamPacket("UNIK_TEAM_MEAS", stranger.data(), stranger.size()), std::invalid_argument);
}

// A packet carries at most 63 receiver MACs: a robot refuses a roster of
// more than 64 robots (naming the limit); a verifier without robot keys
// (unik_replay) takes any roster.
TEST(Authenticator, ARobotRefusesARosterLargerThanAPacketsReceiverMacs) {
  Roster big = testing::testRoster();
  for (int r = 0; r <= kMaxReceivers; ++r) big.keys[r] = testing::testRobotKey(r).publicKey();
  EXPECT_NO_THROW(Authenticator(testing::testKey(), testing::testMission(), big, {{0, testing::testRobotKey(0)}}));
  big.keys[kMaxReceivers + 1] = testing::testRobotKey(kMaxReceivers + 1).publicKey();
  try {
    Authenticator(testing::testKey(), testing::testMission(), big, {{0, testing::testRobotKey(0)}});
    ADD_FAILURE() << "a roster of 65 robots";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("at most 63 teammates"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(Authenticator(testing::testKey(), testing::testMission(), big, {}));
}

// Observer keys: their own public key header (a robot's .pub is refused as
// an observer's and back), their own role in the roster, never sharing a
// key with a robot.
TEST(RosterFile, ListsObserversInTheirOwnRole) {
  TempDir dir;
  std::string error;
  ASSERT_TRUE(RobotKey::generate(dir.file("gs.key"), dir.file("gs.key.pub"), &error, KeyRole::kObserver)) << error;
  ASSERT_TRUE(RobotKey::generate(dir.file("r.key"), dir.file("r.key.pub"), &error)) << error;
  PublicKey pub{};
  RobotKey key;
  ASSERT_TRUE(RobotKey::loadPublic(dir.file("gs.key.pub"), &pub, &error, KeyRole::kObserver)) << error;
  ASSERT_TRUE(RobotKey::load(dir.file("gs.key"), &key, &error, KeyRole::kObserver)) << error;
  EXPECT_EQ(key.publicKey(), pub);
  EXPECT_FALSE(RobotKey::loadPublic(dir.file("gs.key.pub"), &pub, &error));
  EXPECT_NE(error.find("is the public key of an observer"), std::string::npos) << error;
  EXPECT_FALSE(RobotKey::loadPublic(dir.file("r.key.pub"), &pub, &error, KeyRole::kObserver));
  EXPECT_NE(error.find("is the public key of a robot"), std::string::npos) << error;
  EXPECT_FALSE(RobotKey::load(dir.file("missing"), &key, &error, KeyRole::kObserver));
  EXPECT_NE(error.find("unik_keygen observer FILE"), std::string::npos) << error;

  const Mission mission = testing::testMission();
  const Roster with_observer = testing::testRosterWithObserver();
  const std::string text = with_observer.text(testing::testKey(), mission, testing::testAuthorityKey());
  EXPECT_EQ(text.compare(0, 15, "unik-roster-v3 "), 0) << text;
  Roster loaded;
  ASSERT_TRUE(Roster::parse(text, "v3", testing::testKey(), mission, &loaded, &error)) << error;
  EXPECT_EQ(loaded.observers, with_observer.observers);
  EXPECT_EQ(loaded.keys, with_observer.keys);
  EXPECT_EQ(loaded.operators, with_observer.operators);
  int holder = 0;
  ASSERT_TRUE(loaded.holderOf(testing::testObserverKey().publicKey(), &holder));
  EXPECT_EQ(holder, -1);
  EXPECT_EQ(loaded.find(-1), nullptr) << "an observer is no robot";
  // A robot's key as an observer's: refused in either order.
  Roster shared = testing::testRoster();
  shared.observers[1] = testing::testRobotKey(3).publicKey();
  EXPECT_FALSE(Roster::parse(shared.text(testing::testKey(), mission, testing::testAuthorityKey()), "shared", testing::testKey(), mission, &loaded,
                             &error));
  EXPECT_NE(error.find("observer 1 has the public key of robot 3"), std::string::npos) << error;
  Roster zero = testing::testRoster();
  zero.observers[0] = testing::testObserverKey().publicKey();
  EXPECT_FALSE(Roster::parse(zero.text(testing::testKey(), mission, testing::testAuthorityKey()), "zero", testing::testKey(), mission, &loaded,
                             &error));
  EXPECT_NE(error.find("observer number 0 is outside [1, 63]"), std::string::npos) << error;
}

// Operator keys (issue 19): their own public key header, their own role
// and numbers in the v3 roster with its version; a robot's or observer's
// key is never an operator's; v1 and v2 rosters of earlier builds are
// refused, saying how to make a new one (never read as "no operators").
TEST(RosterFile, ListsOperatorsWithAVersionAndRefusesEarlierRosters) {
  TempDir dir;
  std::string error;
  ASSERT_TRUE(RobotKey::generate(dir.file("op.key"), dir.file("op.key.pub"), &error, KeyRole::kOperator)) << error;
  ASSERT_TRUE(RobotKey::generate(dir.file("r.key"), dir.file("r.key.pub"), &error)) << error;
  PublicKey pub{};
  RobotKey key;
  ASSERT_TRUE(RobotKey::loadPublic(dir.file("op.key.pub"), &pub, &error, KeyRole::kOperator)) << error;
  ASSERT_TRUE(RobotKey::load(dir.file("op.key"), &key, &error, KeyRole::kOperator)) << error;
  EXPECT_EQ(key.publicKey(), pub);
  EXPECT_FALSE(RobotKey::loadPublic(dir.file("op.key.pub"), &pub, &error));
  EXPECT_NE(error.find("is the public key of an operator"), std::string::npos) << error;
  EXPECT_FALSE(RobotKey::loadPublic(dir.file("r.key.pub"), &pub, &error, KeyRole::kOperator));
  EXPECT_NE(error.find("is the public key of a robot"), std::string::npos) << error;
  EXPECT_FALSE(RobotKey::load(dir.file("missing"), &key, &error, KeyRole::kOperator));
  EXPECT_NE(error.find("unik_keygen operator FILE"), std::string::npos) << error;

  const Mission mission = testing::testMission();
  Roster roster = testing::testRoster();
  roster.version = 7;
  roster.operators[2] = testing::testOperatorKey(2).publicKey();
  const std::string text = roster.text(testing::testKey(), mission, testing::testAuthorityKey());
  EXPECT_EQ(text.compare(0, 15 + 32 + 2, "unik-roster-v3 " + mission.idHex() + " 7"), 0) << text;
  EXPECT_NE(text.find("\noperator 2 "), std::string::npos) << text;
  Roster loaded;
  ASSERT_TRUE(Roster::parse(text, "v3", testing::testKey(), mission, &loaded, &error)) << error;
  EXPECT_EQ(loaded.version, 7);
  EXPECT_EQ(loaded.operators, roster.operators);
  int n = 0;
  ASSERT_TRUE(loaded.operatorOf(testing::testOperatorKey(2).publicKey(), &n));
  EXPECT_EQ(n, 2);
  int holder = 0;
  EXPECT_FALSE(loaded.holderOf(testing::testOperatorKey(2).publicKey(), &holder)) << "an operator is no receiver";
  EXPECT_FALSE(loaded.operatorOf(testing::testRobotKey(2).publicKey(), &n));
  // A robot's or the observer's key as an operator's: refused.
  Roster shared = testing::testRosterWithObserver();
  shared.operators[2] = testing::testRobotKey(3).publicKey();
  EXPECT_FALSE(Roster::parse(shared.text(testing::testKey(), mission, testing::testAuthorityKey()), "shared", testing::testKey(), mission, &loaded,
                             &error));
  EXPECT_NE(error.find("operator 2 has the public key of robot 3"), std::string::npos) << error;
  shared.operators[2] = testing::testObserverKey().publicKey();
  EXPECT_FALSE(Roster::parse(shared.text(testing::testKey(), mission, testing::testAuthorityKey()), "shared", testing::testKey(), mission, &loaded,
                             &error));
  EXPECT_NE(error.find("operator 2 has the public key of observer 1"), std::string::npos) << error;
  Roster far = testing::testRoster();
  far.operators[kMaxOperators + 1] = testing::testOperatorKey(2).publicKey();
  EXPECT_FALSE(Roster::parse(far.text(testing::testKey(), mission, testing::testAuthorityKey()), "far", testing::testKey(), mission, &loaded,
                             &error));
  EXPECT_NE(error.find("operator number 64 is outside [1, 63]"), std::string::npos) << error;
  Roster unversioned = testing::testRoster();
  unversioned.version = 0;
  EXPECT_FALSE(Roster::parse(unversioned.text(testing::testKey(), mission, testing::testAuthorityKey()), "v0", testing::testKey(), mission,
                             &loaded, &error));
  EXPECT_NE(error.find("version 0 is not >= 1"), std::string::npos) << error;
  // Earlier builds' rosters, with a tag that verifies: refused by their header.
  for (const char* old : {"unik-roster-v1 ", "unik-roster-v2 "}) {
    std::string body = std::string(old) + mission.idHex() + "\nrobot 0 " +
                       toHex(testing::testRobotKey(0).publicKey().data(), 32) + "\n";
    const std::string tagged = roster.text(testing::testKey(), mission, testing::testAuthorityKey());
    EXPECT_FALSE(Roster::parse(body + tagged.substr(tagged.rfind("tag ")), "old", testing::testKey(), mission,
                               &loaded, &error));
    EXPECT_NE(error.find("of an earlier build"), std::string::npos) << error;
    EXPECT_NE(error.find("unik_keygen roster"), std::string::npos) << error;
    EXPECT_NE(error.find("--operator"), std::string::npos) << error;
  }
}

// Issue 19: a roster passes only with the mission authority's signature:
// one made with the team key alone (a robot's files), signed by another
// key, or edited after signing is refused; the authority of another
// mission file does not verify it either.
TEST(RosterFile, RefusesRostersNotSignedByTheMissionAuthority) {
  const Mission mission = testing::testMission();
  const Roster roster = testing::testRoster();
  const std::string good = roster.text(testing::testKey(), mission, testing::testAuthorityKey());
  Roster loaded;
  std::string error;
  ASSERT_TRUE(Roster::parse(good, "good", testing::testKey(), mission, &loaded, &error)) << error;
  EXPECT_NE(good.rfind("\nsignature "), std::string::npos);
  // A robot holding the team key tags a roster of its own and signs it with its robot key.
  Roster forged = roster;
  forged.operators[1] = testing::testOperatorKey(7).publicKey();  // the forger's own operator key
  Mission claimed = mission;
  claimed.authority = testing::testRobotKey(2).publicKey();
  const std::string by_robot = forged.text(testing::testKey(), claimed, testing::testRobotKey(2));
  EXPECT_FALSE(Roster::parse(by_robot, "by_robot", testing::testKey(), mission, &loaded, &error));
  EXPECT_NE(error.find("does not verify under the mission authority"), std::string::npos) << error;
  // Without the signature line.
  const std::string unsigned_text = good.substr(0, good.rfind("signature "));
  EXPECT_FALSE(Roster::parse(unsigned_text, "unsigned", testing::testKey(), mission, &loaded, &error));
  EXPECT_NE(error.find("not signed by the mission authority"), std::string::npos) << error;
  // Edited after signing and re-tagged with the team key: the tag passes, the signature does not.
  Roster edited = roster;
  edited.operators[1] = testing::testOperatorKey(7).publicKey();
  std::string retagged = edited.text(testing::testKey(), mission, testing::testAuthorityKey());
  retagged = retagged.substr(0, retagged.rfind("signature ")) + good.substr(good.rfind("signature "));
  EXPECT_FALSE(Roster::parse(retagged, "edited", testing::testKey(), mission, &loaded, &error));
  EXPECT_NE(error.find("does not verify under the mission authority"), std::string::npos) << error;
  // The right authority's roster under a mission file naming another authority.
  Mission other_authority = mission;
  other_authority.authority = testing::testAuthorityKey(9).publicKey();
  EXPECT_FALSE(Roster::parse(good, "good", testing::testKey(), other_authority, &loaded, &error));
  EXPECT_THROW(roster.text(testing::testKey(), mission, testing::testAuthorityKey(9)), std::invalid_argument);
}

// The observer key given to an Authenticator must be the roster's observer
// key: a robot's key (named) or an unlisted key is refused; the observer's
// key as a robot's is named too.
TEST(Authenticator, AnObserverKeyMustBeTheRostersObserverKey) {
  const Roster roster = testing::testRosterWithObserver();
  const RobotKey robot2 = testing::testRobotKey(2), stranger = testing::testObserverKey(9);
  const auto message = [&](const RobotKey* observer, std::map<int, RobotKey> own = {}) {
    try {
      Authenticator(testing::testKey(), testing::testMission(), roster, own, observer);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message(&robot2).find("is robot 2's key in the roster"), std::string::npos) << message(&robot2);
  EXPECT_NE(message(&stranger).find("not listed in the roster"), std::string::npos) << message(&stranger);
  const std::string as_robot = message(nullptr, {{0, testing::testObserverKey()}});
  EXPECT_NE(as_robot.find("it is observer 1's key"), std::string::npos) << as_robot;
  // The room for receiver MACs counts observers too: 63 robots and 2 observers do not fit.
  Roster big = roster;
  for (int r = 0; r < kMaxReceivers; ++r) big.keys[r] = testing::testRobotKey(r).publicKey();
  big.observers[2] = testing::testObserverKey(5).publicKey();
  const RobotKey observer = testing::testObserverKey();
  try {
    Authenticator(testing::testKey(), testing::testMission(), big, {}, &observer);
    ADD_FAILURE() << "63 robots and 2 observers";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("at most 63 teammates and observers"), std::string::npos) << e.what();
  }
}

// The pairwise key of the mission-bound derivation, from both ends: k_ij == k_ji, and a
// robot outside the pair gets another.
TEST(RobotKey, PairKeysAgreeFromBothEndsAndDifferForAnotherPair) {
  const Mission mission = testing::testMission();
  const RobotKey k1 = testing::testRobotKey(1), k2 = testing::testRobotKey(2), k4 = testing::testRobotKey(4);
  std::array<uint8_t, 32> k12{}, k21{}, k14{};
  ASSERT_TRUE(k1.pairKey(1, 2, k2.publicKey(), mission.id.data(), mission.id.size(), &k12));
  ASSERT_TRUE(k2.pairKey(2, 1, k1.publicKey(), mission.id.data(), mission.id.size(), &k21));
  ASSERT_TRUE(k1.pairKey(1, 4, k4.publicKey(), mission.id.data(), mission.id.size(), &k14));
  EXPECT_EQ(k12, k21);
  EXPECT_NE(k12, k14);
  PublicKey low_order{};  // the identity point: refused, no key
  low_order[0] = 1;
  std::array<uint8_t, 32> none{};
  EXPECT_FALSE(k1.pairKey(1, 9, low_order, mission.id.data(), mission.id.size(), &none));
}

TEST(Authenticator, PacketsOfAnotherMissionDoNotVerify) {
  const Authenticator a(testing::testKey(), testing::testMission(1));
  const Authenticator b(testing::testKey(), testing::testMission(2));
  std::vector<uint8_t> packet(100, 0x5a);
  a.sign("UNIK_TEAM_MEAS", packet.data(), packet.size());
  EXPECT_TRUE(a.verify("UNIK_TEAM_MEAS", packet.data(), packet.size()));
  EXPECT_FALSE(b.verify("UNIK_TEAM_MEAS", packet.data(), packet.size()));
}

TEST(Authenticator, TagCoversEveryByteTheChannelAndTheKey) {
  const Authenticator auth(testing::testKey(), testing::testMission());
  std::vector<uint8_t> packet(100);
  for (size_t i = 0; i < packet.size(); ++i) packet[i] = static_cast<uint8_t>(i);
  auth.sign("UNIK_TEAM_MEAS", packet.data(), packet.size());
  EXPECT_TRUE(auth.verify("UNIK_TEAM_MEAS", packet.data(), packet.size()));
  EXPECT_FALSE(auth.verify("UNIK_TEAM_HEARTBEAT", packet.data(), packet.size()));
  EXPECT_FALSE(Authenticator(testing::testKey(1), testing::testMission()).verify("UNIK_TEAM_MEAS", packet.data(), packet.size()));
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
  OccupancyParams& o = c.params.occupancy;
  o.prior_probability = 0.07;
  o.target_detection.coefficient = 0.018;
  o.target_detection.exponent = 3.2;
  o.empty_detection.coefficient = 0.004;
  o.empty_detection.exponent = 0.5;
  o.location.radial_sigma_cells = 0.6;
  o.report_threshold = 0.2;
  o.support_rule = SupportRule::kMaxHalf;
  o.robustness = {0.03, 0.02};
  c.params.robust = {0.15, 0.08};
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

// Every OccupancyParams field travels in estimator_config_t (configFields):
// a new field needs one there too.
static_assert(sizeof(OccupancyParams) == 80, "OccupancyParams changed: update estimator_config_t and configFields");
static_assert(sizeof(RowRobustness) == 16, "RowRobustness changed: update estimator_config_t and configFields");

TEST(Conversions, RobustConfigRebuildsTheSameFilterModel) {
  EstimatorConfig in = unusualConfig();
  in.inference = InferenceMethod::kRobust;
  unik_lcm::estimator_config_t msg;
  toLcm(in, &msg);
  EXPECT_EQ(msg.version, 4);  // issue 19: the writer's signature
  EXPECT_EQ(msg.inference, "robust");
  EXPECT_EQ(msg.robust_false_alarm, 0.15);
  EXPECT_EQ(msg.robust_miss, 0.08);
  EstimatorConfig out;
  std::string error;
  ASSERT_TRUE(fromLcm(msg, &out, &error)) << error;
  EXPECT_EQ(out.inference, InferenceMethod::kRobust);
  EXPECT_EQ(out.params.robust.false_alarm, 0.15);
  EXPECT_EQ(out.params.robust.miss, 0.08);
  EXPECT_EQ(out.params.occupancy.robustness.false_alarm, 0.03);
  EXPECT_EQ(out.params.occupancy.robustness.miss, 0.02);
  EXPECT_EQ(configDifference(in, out), "");
  msg.robust_miss = 0.7;  // outside [0, 0.5]: refused by name, not rebuilt
  EXPECT_FALSE(fromLcm(msg, &out, &error));
  EXPECT_NE(error.find("miss"), std::string::npos) << error;
  msg.robust_miss = 0.08;
  msg.version = 2;  // a log of the layout before the robustness fields
  EXPECT_FALSE(fromLcm(msg, &out, &error));
  EXPECT_NE(error.find("version 2"), std::string::npos) << error;
}

TEST(Conversions, OccupancyConfigRebuildsTheSameFilterModel) {
  EstimatorConfig in = unusualConfig();
  in.inference = InferenceMethod::kOccupancy;
  OccupancyParams& p = in.params.occupancy;
  p.prior_probability = 0.031;
  p.target_detection = {0.004, 2.5};
  p.empty_detection = {0.0007, 1.5};
  p.location.radial_sigma_cells = 0.8;
  p.report_threshold = 0.25;
  p.support_rule = SupportRule::kMaxHalf;
  unik_lcm::estimator_config_t msg;
  toLcm(in, &msg);
  EXPECT_EQ(msg.inference, "occupancy");
  EstimatorConfig out;
  std::string error;
  ASSERT_TRUE(fromLcm(msg, &out, &error)) << error;
  EXPECT_EQ(out.inference, InferenceMethod::kOccupancy);
  const OccupancyParams& o = out.params.occupancy;
  EXPECT_EQ(o.prior_probability, 0.031);
  EXPECT_EQ(o.target_detection.coefficient, 0.004);
  EXPECT_EQ(o.target_detection.exponent, 2.5);
  EXPECT_EQ(o.empty_detection.coefficient, 0.0007);
  EXPECT_EQ(o.empty_detection.exponent, 1.5);
  EXPECT_EQ(o.location.radial_sigma_cells, 0.8);
  EXPECT_EQ(o.report_threshold, 0.25);
  EXPECT_EQ(o.support_rule, SupportRule::kMaxHalf);
  EXPECT_EQ(configDifference(in, out), "");
  out.params.occupancy.empty_detection.coefficient = 0.0008;
  EXPECT_NE(configDifference(in, out).find("occupancy_empty_detection_coefficient"), std::string::npos);
  msg.occupancy_support_rule = "majority";
  EXPECT_FALSE(fromLcm(msg, &out, &error));
  EXPECT_NE(error.find("majority"), std::string::npos);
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
}  // namespace unik::team
