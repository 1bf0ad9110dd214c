// Parameters, with a ROS master (rostest params.test): every YAML in config/
// (whoever wrote it: robot, sensor, world and calibrated sensor files) loads
// with the real rosparam loader and validates through the loaders the nodes
// use, with no key that no node reads; and each node given a bad parameter
// exits non-zero with a message naming it.
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <ros/ros.h>

#include "unik_search/lcm/ros/bridge_params.hpp"
#include "unik_search/perception/ros/detector_node.hpp"
#include "unik_search/ros/demo_monitor.hpp"
#include "unik_search/ros/executive_node.hpp"
#include "unik_search/ros/params.hpp"
#include "unik_search/perception/ros/sim_base_node.hpp"
#include "unik_search/ros/team_relay.hpp"
#include "unik_search/ros/team_view.hpp"

namespace fs = std::filesystem;

namespace {

std::vector<std::string> configFiles() {
  std::vector<std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(fs::path(UNIK_SOURCE_DIR) / "config")) {
    const std::string ext = entry.path().extension().string();
    if (entry.is_regular_file() && (ext == ".yaml" || ext == ".yml")) {
      files.push_back(fs::relative(entry.path(), UNIK_SOURCE_DIR).string());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::string testName(std::string path) {
  for (char& c : path) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return path;
}

// A fresh team key file (mode 0600) in the temp folder, removed at exit.
struct TempTeamKey {
  std::string path;
  explicit TempTeamKey(const std::string& suffix)
      : path((fs::temp_directory_path() / ("unik_params_test_" + std::to_string(::getpid()) + suffix)).string()) {
    std::string error;
    fs::remove(path);
    if (!unik::team::TeamKey::generate(path, &error)) ADD_FAILURE() << error;
  }
  ~TempTeamKey() { fs::remove(path); }
};

// A valid team key (mode 0600) for the bridge's parameters.
std::string teamKeyFile() {
  static const TempTeamKey key(".key");
  return key.path;
}

// The mission authority's key (a fixed seed): it signs the rosters below.
unik::team::RobotKey authorityKey() {
  std::array<uint8_t, unik::team::RobotKey::kSeedBytes> seed{};
  seed.fill(0x22);
  return unik::team::RobotKey::fromSeed(seed);
}

// A valid mission file for the bridge's parameters, removed at exit.
std::string missionFile() {
  struct File {
    std::string path = (fs::temp_directory_path() / ("unik_params_test_" + std::to_string(::getpid()) + ".mission")).string();
    File() {
      std::string error;
      fs::remove(path);
      if (!unik::team::Mission::generate(
              path, unik::team::Mission::fresh(unik::team::nowMicros(), 3600.0, authorityKey().publicKey()), &error)) {
        ADD_FAILURE() << error;
      }
    }
    ~File() { fs::remove(path); }
  };
  static const File file;
  return file.path;
}

// Robot 0's own key (mode 0600), removed at exit.
std::string robotKeyFile() {
  struct Key {
    std::string path = (fs::temp_directory_path() / ("unik_params_test_" + std::to_string(::getpid()) + ".robot_0.key")).string();
    Key() {
      std::string error;
      fs::remove(path);
      fs::remove(path + ".pub");
      if (!unik::team::RobotKey::generate(path, path + ".pub", &error)) ADD_FAILURE() << error;
    }
    ~Key() {
      fs::remove(path);
      fs::remove(path + ".pub");
    }
  };
  static const Key key;
  return key.path;
}

// The roster of the mission above (robot 0: robotKeyFile(); robot 1: a key
// of its own), tagged with `team_key` (default: teamKeyFile()), removed at exit.
std::string rosterFile(const std::string& team_key = "") {
  struct File {
    std::string path;
    explicit File(const std::string& team_key_path, const std::string& name) {
      path = (fs::temp_directory_path() / ("unik_params_test_" + std::to_string(::getpid()) + name)).string();
      std::string error;
      fs::remove(path);
      unik::team::TeamKey key;
      unik::team::Mission mission;
      unik::team::Roster roster;
      unik::team::PublicKey robot0{};
      if (!unik::team::TeamKey::load(team_key_path, &key, &error) ||
          !unik::team::Mission::load(missionFile(), &mission, &error) ||
          !unik::team::RobotKey::loadPublic(robotKeyFile() + ".pub", &robot0, &error)) {
        ADD_FAILURE() << error;
        return;
      }
      std::array<uint8_t, unik::team::RobotKey::kSeedBytes> seed{};
      seed.fill(0x11);
      roster.keys[0] = robot0;
      roster.keys[1] = unik::team::RobotKey::fromSeed(seed).publicKey();
      if (!unik::team::Roster::generate(path, roster, key, mission, authorityKey(), &error)) ADD_FAILURE() << error;
    }
    ~File() { fs::remove(path); }
  };
  if (!team_key.empty()) {
    static const File other(team_key, ".other_roster");
    return other.path;
  }
  static const File file(teamKeyFile(), ".roster");
  return file.path;
}

// A team key other than teamKeyFile().
std::string otherTeamKeyFile() {
  static const TempTeamKey key(".other.key");
  return key.path;
}

int run(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

class ConfigFile : public ::testing::TestWithParam<std::string> {};

TEST(ConfigFiles, ThereAreSome) { EXPECT_GE(configFiles().size(), 4u); }

TEST_P(ConfigFile, LoadsAndValidates) {
  const std::string file = GetParam();
  const std::string ns = "/config_test/" + testName(file);
  const std::string path = std::string(UNIK_SOURCE_DIR) + "/" + file;
  ASSERT_EQ(run("rosparam load '" + path + "' " + ns), 0) << "rosparam cannot load " << file;
  ros::NodeHandle nh(ns);
  // What launch files set next to the file.
  nh.setParam("robot_id", 0);
  nh.setParam("team_size", 2);
  nh.setParam("agents", 2);
  nh.setParam("seed", 3);
  nh.setParam("team_key_file", teamKeyFile());
  nh.setParam("mission_file", missionFile());
  nh.setParam("robot_key_file", robotKeyFile());
  nh.setParam("roster_file", rosterFile());

  // What a file is for follows from its groups: the world's, or the
  // robots' (estimator and planner; a sensor file is loaded by both).
  std::set<std::string> groups;
  std::vector<std::string> names;
  ASSERT_TRUE(nh.getParamNames(names));
  for (const std::string& name : names) {
    if (name.compare(0, ns.size() + 1, ns + "/") != 0) continue;
    const std::string rest = name.substr(ns.size() + 1);
    const std::string group = rest.substr(0, rest.find('/'));
    if (rest.find('/') != std::string::npos) groups.insert(group);
  }
  auto within = [&](const std::set<std::string>& allowed) {
    return std::all_of(groups.begin(), groups.end(), [&](const std::string& g) { return allowed.count(g) > 0; });
  };
  auto expectAllRead = [&](const unik::node::ParamReader& reader, const std::vector<std::string>& node_groups) {
    const std::vector<std::string> unread = reader.unreadParameters(node_groups);
    EXPECT_TRUE(unread.empty()) << file << " sets parameters no node reads (typos?), first: "
                                << (unread.empty() ? "" : unread.front());
  };
  try {
    if (groups.count("world") && within({"grid", "sensor", "world"})) {
      unik::node::ParamReader world(nh);
      const unik::node::WorldParams w = unik::node::loadWorldParams(world);
      EXPECT_EQ(w.agents, 2);
      expectAllRead(world, unik::node::worldGroups());
    } else if (groups.count("detector") && within({"grid", "sensor", "detector"})) {
      // Model files are checked when the node loads them, not here.
      unik::node::ParamReader detector(nh);
      const unik::node::DetectorNodeParams d = unik::node::loadDetectorNodeParams(detector);
      EXPECT_EQ(d.robot_id, 0);
      expectAllRead(detector, unik::node::detectorGroups());
    } else if (groups.count("executive") && within({"grid", "executive"})) {
      unik::node::ParamReader executive(nh);
      const unik::node::ExecutiveNodeParams x = unik::node::loadExecutiveParams(executive);
      EXPECT_TRUE(x.mission.validate().empty());
      expectAllRead(executive, unik::node::executiveGroups());
    } else if (groups.count("base") && within({"grid", "sensor", "base"})) {
      unik::node::ParamReader base(nh);
      const unik::node::SimBaseNodeParams b = unik::node::loadSimBaseParams(base);
      EXPECT_EQ(b.robot_id, 0);
      expectAllRead(base, unik::node::simBaseGroups());
    } else if (groups.count("view") && within({"grid", "sensor", "view", "subscribers", "publishers"})) {
      unik::node::ParamReader view(nh);
      const unik::node::TeamViewParams v = unik::node::loadTeamViewParams(view);
      EXPECT_EQ(v.team_size, 2);
      expectAllRead(view, unik::node::teamViewGroups());
    } else if (!groups.empty() && within({"grid", "sensor", "inference", "mission", "estimator", "planner", "bridge"})) {
      unik::node::ParamReader estimator(nh);
      const unik::node::EstimatorParams e = unik::node::loadEstimatorParams(estimator);
      EXPECT_EQ(e.robot_id, 0);
      unik::node::ParamReader planner(nh);
      const unik::node::PlannerParams p = unik::node::loadPlannerParams(planner);
      EXPECT_EQ(p.team_size, 2);
      EXPECT_TRUE(p.inference.params.validate().empty());
      // Both nodes must run the same inference for the planner's replica.
      EXPECT_EQ(e.inference.method, p.inference.method);
      expectAllRead(estimator, unik::node::estimatorGroups());
      expectAllRead(planner, unik::node::plannerGroups());
      if (groups.count("bridge")) {
        unik::node::ParamReader bridge(nh);
        const unik::node::BridgeParams b = unik::node::loadBridgeParams(bridge);
        EXPECT_EQ(b.lcm_url, unik::node::kDefaultLcmUrl);
        EXPECT_EQ(b.grid.cellCount(), e.grid.cellCount()) << "the bridge and the estimator read one grid";
        expectAllRead(bridge, unik::node::bridgeGroups());
      }
    } else {
      std::string list;
      for (const std::string& g : groups) list += " " + g;
      ADD_FAILURE() << file << ": no node reads the groups {" << list
                    << " } (add a loader to this test when adding a kind of config)";
    }
  } catch (const unik::node::ParamError& e) {
    ADD_FAILURE() << file << ": " << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(Shipped, ConfigFile, ::testing::ValuesIn(configFiles()),
                         [](const auto& info) { return testName(info.param); });

struct BadParameter {
  std::string label;
  std::string node;                                        // executable
  std::vector<std::pair<std::string, std::string>> valid;  // key, YAML value
  std::string key;                                         // "" : leave `valid` as is
  std::string value;                                       // YAML
  std::string expect;                                      // in the node's output
  std::string environment = "";                            // before the command ("env -u HOME ")
};

std::ostream& operator<<(std::ostream& out, const BadParameter& c) { return out << c.label; }

const std::vector<std::pair<std::string, std::string>> kRobot{{"robot_id", "0"}, {"team_size", "2"}};

// The team key and the mission only (no robot key, no roster).
std::vector<std::pair<std::string, std::string>> withTeamKey(std::vector<std::pair<std::string, std::string>> valid) {
  valid.emplace_back("team_key_file", teamKeyFile());
  valid.emplace_back("mission_file", missionFile());
  return valid;
}

std::vector<std::pair<std::string, std::string>> withKey(std::vector<std::pair<std::string, std::string>> valid) {
  valid = withTeamKey(valid);
  valid.emplace_back("robot_key_file", robotKeyFile());
  valid.emplace_back("roster_file", rosterFile());
  return valid;
}

std::vector<std::pair<std::string, std::string>> without(std::vector<std::pair<std::string, std::string>> valid,
                                                         const std::string& key) {
  valid.erase(std::remove_if(valid.begin(), valid.end(), [&](const auto& kv) { return kv.first == key; }), valid.end());
  return valid;
}

std::vector<BadParameter> badParameters() {
  return {
      {"world_negative_width", "world_node", {{"agents", "2"}}, "grid/width", "-3", "grid/width"},
      {"world_speed_zero", "world_node", {{"agents", "2"}}, "world/speed", "0.0", "world/speed"},
      {"world_text_time_scale", "world_node", {{"agents", "2"}}, "world/time_scale", "fast", "world/time_scale"},
      {"world_too_many_targets", "world_node", {{"agents", "1"}, {"grid/width", "3"}, {"grid/height", "3"}},
       "world/targets", "10", "world/targets"},
      {"world_missing_agents", "world_node", {}, "", "", "agents is required"},
      {"estimator_unknown_method", "estimator_node", kRobot, "inference/method", "kalman", "inference/method"},
      {"estimator_robot_outside_team", "estimator_node", kRobot, "robot_id", "2", "robot_id"},
      {"estimator_exponent_as_text", "estimator_node", kRobot, "inference/nats/initial_gamma", "'1.0e8'",
       "signed exponent"},
      {"estimator_empty_topic", "estimator_node", kRobot, "estimator/publishers/belief/topic", "''",
       "estimator/publishers/belief/topic"},
      {"estimator_missing_team_size", "estimator_node", {{"robot_id", "0"}}, "", "", "team_size is required"},
      {"planner_negative_travel_penalty", "planner_node", kRobot, "planner/travel_penalty", "-1.0",
       "planner/travel_penalty"},
      {"planner_unknown_algorithm", "planner_node", kRobot, "planner/algorithm", "greedy", "planner/algorithm"},
      {"planner_observer_id", "planner_node", kRobot, "robot_id", "-1", "robot_id"},
      {"planner_bad_fov", "planner_node", kRobot, "sensor/fov_half_angle_deg", "200.0", "sensor/fov_half_angle_deg"},
      {"world_negative_empty_noise", "world_node", {{"agents", "2"}}, "sensor/empty_detection_coefficient", "-0.1",
       "sensor/empty_detection_coefficient"},
      {"relay_zero_queue", "team_relay_node", {}, "publishers/team/queue_size", "0", "publishers/team/queue_size"},
      {"monitor_missing_out_dir", "demo_monitor_node", {{"agents", "2"}, {"targets", "1"}}, "", "", "out_dir"},
      {"bridge_missing_key", "lcm_bridge_node", kRobot, "", "", "team_key_file is required"},
      {"bridge_absent_key_file", "lcm_bridge_node", kRobot, "team_key_file", "/nonexistent/team.key",
       "/nonexistent/team.key"},
      {"bridge_missing_mission", "lcm_bridge_node", {{"robot_id", "0"}, {"team_size", "2"}, {"team_key_file", teamKeyFile()}},
       "", "", "mission_file is required"},
      {"bridge_absent_mission_file", "lcm_bridge_node", withKey(kRobot), "mission_file", "/nonexistent/mission",
       "/nonexistent/mission"},
      {"bridge_robot_outside_team", "lcm_bridge_node", kRobot, "robot_id", "2", "robot_id"},
      {"bridge_robot_below_observer", "lcm_bridge_node", kRobot, "robot_id", "-2", "robot_id"},
      {"bridge_observer_with_durable_log", "lcm_bridge_node",
       without(withKey({{"robot_id", "-1"}, {"team_size", "2"}}), "robot_key_file"), "bridge/durable_log",
       "/tmp/observer.lcmlog", "an observer (robot_id -1) keeps no durable log"},
      // An observer sends nothing, so it holds no robot key (a key given is a mistake).
      {"bridge_observer_with_robot_key", "lcm_bridge_node", withKey({{"robot_id", "-1"}, {"team_size", "2"}}), "", "",
       "an observer (robot_id -1) signs nothing"},
      // The ground station's observer key (optional): an observer's own, listed in the roster.
      {"bridge_observer_key_is_a_robot_key", "lcm_bridge_node",
       without(withKey({{"robot_id", "-1"}, {"team_size", "2"}}), "robot_key_file"), "observer_key_file",
       robotKeyFile(), "is robot 0's key in the roster"},
      {"bridge_observer_key_not_in_roster", "lcm_bridge_node",
       without(withKey({{"robot_id", "-1"}, {"team_size", "2"}}), "robot_key_file"), "observer_key_file",
       otherTeamKeyFile(), "is not an observer key the roster"},
      {"bridge_robot_with_observer_key", "lcm_bridge_node", withKey(kRobot), "observer_key_file", otherTeamKeyFile(),
       "is set, but robot 0 is no observer"},
      {"team_view_missing_team_size", "team_view_node", {}, "", "", "team_size is required"},
      {"team_view_zero_period", "team_view_node", {{"team_size", "2"}}, "view/period", "0.0", "view/period"},
      {"team_view_zero_path", "team_view_node", {{"team_size", "2"}}, "view/max_path", "0", "view/max_path"},
      // Per-robot signatures (issue 14, finding 7): required, and verified.
      {"bridge_missing_robot_key", "lcm_bridge_node", withTeamKey(kRobot), "", "", "robot_key_file is required"},
      {"bridge_missing_roster", "lcm_bridge_node", without(withKey(kRobot), "roster_file"), "", "",
       "roster_file is required"},
      {"bridge_roster_of_another_team_key", "lcm_bridge_node", withKey(kRobot), "roster_file",
       rosterFile(otherTeamKeyFile()), "does not verify with this team key"},
      // A well-formed key that is not the one the roster lists for robot 0.
      {"bridge_robot_key_not_in_roster", "lcm_bridge_node", withKey(kRobot), "robot_key_file", otherTeamKeyFile(),
       "is not the key the roster"},
      // Failures that need a valid key (the LCM URL is only used after every
      // other parameter passed: none of these starts LCM).
      {"bridge_negative_budget", "lcm_bridge_node", withKey(kRobot), "bridge/budget_bytes_per_s", "-1.0",
       "bridge/budget_bytes_per_s"},
      {"bridge_zero_queue", "lcm_bridge_node", withKey(kRobot), "bridge/queues/inbound", "0", "bridge/queues/inbound"},
      // Issue 19: no boot counter file under /tmp; without $HOME and
      // $ROS_HOME (and the parameter) the bridge does not start.
      {"bridge_no_home_for_the_boot_counter", "lcm_bridge_node", withKey(kRobot), "", "",
       "/bad_bridge_no_home_for_the_boot_counter/bridge/boot_counter_file is not set, and neither $ROS_HOME nor "
       "$HOME is",
       "env -u HOME -u ROS_HOME ROS_LOG_DIR=" + fs::temp_directory_path().string() + " "},
      {"bridge_not_a_url", "lcm_bridge_node", withKey(kRobot), "lcm_url", "239.255.76.67:7667", "lcm_url"},
      // LCM cannot start on it (good() is false): no socket is opened.
      {"bridge_unknown_provider", "lcm_bridge_node", withKey(kRobot), "lcm_url", "bogus://nowhere",
       "LCM could not start"},
      {"world_unknown_sensor", "world_node", {{"agents", "1"}}, "world/sensor", "lidar", "world/sensor"},
      {"world_camera_missing_video", "world_node", {{"agents", "1"}, {"world/sensor", "camera"}},
       "world/camera/video", "/nonexistent/vtest.avi", "world/camera/video"},
      {"detector_missing_robot_id", "detector_node", {}, "", "", "robot_id is required"},
      {"detector_input_not_multiple_of_32", "detector_node", {{"robot_id", "0"}}, "detector/input_width", "1000",
       "detector/input_width"},
      {"detector_unknown_depth_kind", "detector_node", {{"robot_id", "0"}}, "detector/depth_kind", "disparity",
       "detector/depth_kind"},
      {"detector_tiles_overlap_too_wide", "detector_node", {{"robot_id", "0"}}, "detector/tiles/overlap", "400",
       "detector/tiles/overlap"},
      {"detector_tiles_scale_too_large", "detector_node", {{"robot_id", "0"}}, "detector/tiles/scale", "20.0",
       "detector/tiles/scale"},
      {"detector_tiles_negative_ground_relief", "detector_node", {{"robot_id", "0"}}, "detector/tiles/ground_relief",
       "-0.5", "detector/tiles/ground_relief"},
      {"detector_person_check_heights_inverted", "detector_node", {{"robot_id", "0"}},
       "detector/person_check/min_height", "3.0", "detector/person_check/max_height"},
      {"detector_person_check_zero_ground_gap", "detector_node", {{"robot_id", "0"}},
       "detector/person_check/max_ground_gap", "0.0", "detector/person_check/max_ground_gap"},
      {"world_camera_negative_trees", "world_node", {{"agents", "1"}, {"world/sensor", "camera"}},
       "world/camera/trees", "-5.0", "world/camera/trees"},
      {"world_camera_terrain_above_the_camera", "world_node", {{"agents", "1"}, {"world/sensor", "camera"}},
       "world/camera/terrain", "1.2", "world/camera/terrain"},
      // A missing model file: the message names the file and how to get it.
      {"detector_missing_model", "detector_node", {{"robot_id", "0"}, {"detector/model_dir", "/nonexistent"}},
       "detector/names", "coco.names",
       "class names file '/nonexistent/coco.names' is missing or not a regular file; run scripts/setup"},
  };
}

class NodeWithBadParameter : public ::testing::TestWithParam<BadParameter> {};

TEST_P(NodeWithBadParameter, ExitsNonZeroNamingIt) {
  const BadParameter& c = GetParam();
  const std::string name = "bad_" + c.label;
  // rosparam set parses YAML like a launch file does.
  for (const auto& [key, value] : c.valid) {
    ASSERT_EQ(run("rosparam set -- /" + name + "/" + key + " \"" + value + "\""), 0);
  }
  if (!c.key.empty()) {
    ASSERT_EQ(run("rosparam set -- /" + name + "/" + c.key + " \"" + c.value + "\""), 0);
  }
  const std::string log = (fs::temp_directory_path() / (name + ".log")).string();
  const int rc = run(c.environment + "timeout 30 " + std::string(UNIK_NODE_DIR) + "/" + c.node + " __name:=" + name +
                     " > " + log + " 2>&1");
  const std::string output = readFile(log);
  EXPECT_NE(rc, 0) << output;
  EXPECT_NE(rc, 124) << c.node << " kept running with a bad parameter:\n" << output;
  EXPECT_EQ(rc, 2) << output;
  EXPECT_NE(output.find(c.expect), std::string::npos) << "expected '" << c.expect << "' in:\n" << output;
  EXPECT_NE(output.find("FATAL"), std::string::npos) << output;
  if (!c.key.empty() && c.expect == c.key) {
    // Named in full, as the user would look it up.
    EXPECT_NE(output.find("/" + name + "/" + c.key), std::string::npos) << output;
  }
  fs::remove(log);
}

INSTANTIATE_TEST_SUITE_P(Nodes, NodeWithBadParameter, ::testing::ValuesIn(badParameters()),
                         [](const auto& info) { return info.param.label; });

TEST(BridgeKey, AGroupOrWorldReadableKeyStopsTheBridge) {
  const std::string key = (fs::temp_directory_path() / ("unik_loose_" + std::to_string(::getpid()) + ".key")).string();
  std::string error;
  fs::remove(key);
  ASSERT_TRUE(unik::team::TeamKey::generate(key, &error)) << error;
  fs::permissions(key, fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  const std::string name = "bad_bridge_loose_key";
  for (const auto& [k, v] : kRobot) ASSERT_EQ(run("rosparam set -- /" + name + "/" + k + " \"" + v + "\""), 0);
  ASSERT_EQ(run("rosparam set -- /" + name + "/team_key_file \"" + key + "\""), 0);
  ASSERT_EQ(run("rosparam set -- /" + name + "/mission_file \"" + missionFile() + "\""), 0);
  const std::string log = (fs::temp_directory_path() / (name + ".log")).string();
  const int rc = run("timeout 30 " + std::string(UNIK_NODE_DIR) + "/lcm_bridge_node __name:=" + name + " > " + log +
                     " 2>&1");
  const std::string output = readFile(log);
  EXPECT_EQ(rc, 2) << output;
  EXPECT_NE(output.find("/" + name + "/team_key_file"), std::string::npos) << output;
  EXPECT_NE(output.find("chmod 600"), std::string::npos) << output;
  fs::remove(log);
  fs::remove(key);
}

}  // namespace
