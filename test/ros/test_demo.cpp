// scripts/demo end to end (it starts its own ROS master): bad arguments exit
// 2 with the usage; a small run writes summary.json (the documented schema),
// belief.png and a bag, exits 0, and leaves no ROS process behind; so does a
// run with the camera world and detector_node in the loop; Ctrl-C
// stops it with status 1, writes what it has and leaves nothing behind.
#include <arpa/inet.h>
#include <dirent.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "../perception/test_support.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kDemo = std::string(UNIK_SOURCE_DIR) + "/scripts/demo";

std::string readFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

int exitStatus(int status) { return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status); }

// Starts the demo in its own process group (as a shell's foreground job
// would be) with output to `log`; returns its pid.
pid_t startDemo(const std::vector<std::string>& args, const fs::path& log, int port,
                const std::vector<std::pair<std::string, std::string>>& environment = {}) {
  const pid_t pid = fork();
  if (pid == 0) {
    setpgid(0, 0);
    const std::string redirect = log.string();
    freopen(redirect.c_str(), "w", stdout);
    dup2(fileno(stdout), STDERR_FILENO);
    setenv("UNIK_DEMO_PORT", std::to_string(port).c_str(), 1);
    setenv("UNIK_BUILD", UNIK_BUILD_DIR, 1);
    for (const auto& [name, value] : environment) setenv(name.c_str(), value.c_str(), 1);
    std::vector<char*> argv{const_cast<char*>("bash"), const_cast<char*>(kDemo.c_str())};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv("/bin/bash", argv.data());
    _exit(127);
  }
  return pid;
}

// Waits for `pid` at most timeout_s; kills its group and fails on timeout.
int waitDemo(pid_t pid, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > end) {
      kill(-pid, SIGKILL);
      waitpid(pid, &status, 0);
      ADD_FAILURE() << "scripts/demo did not finish in " << timeout_s << " s";
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return exitStatus(status);
}

// Processes whose environment points at the demo's master.
std::vector<std::string> rosProcessesOn(int port) {
  const std::string needle = "ROS_MASTER_URI=http://127.0.0.1:" + std::to_string(port);
  std::vector<std::string> found;
  DIR* proc = opendir("/proc");
  while (dirent* entry = proc ? readdir(proc) : nullptr) {
    const std::string name = entry->d_name;
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    const std::string environ = readFile("/proc/" + name + "/environ");
    std::string variable;
    std::istringstream vars(environ);
    while (std::getline(vars, variable, '\0')) {
      if (variable == needle) {
        std::string cmdline = readFile("/proc/" + name + "/cmdline");
        std::replace(cmdline.begin(), cmdline.end(), '\0', ' ');
        found.push_back(name + ": " + cmdline);
        break;
      }
    }
  }
  if (proc) closedir(proc);
  return found;
}

// A port nothing listens on now (the demo refuses a busy one).
int freePort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  address.sin_port = 0;
  socklen_t length = sizeof(address);
  int port = -1;
  if (fd >= 0 && bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) == 0 &&
      getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) == 0) {
    port = ntohs(address.sin_port);
  }
  if (fd >= 0) close(fd);
  return port;
}

class Demo : public ::testing::Test {
 protected:
  void SetUp() override {
    out_ = fs::temp_directory_path() / ("unik_demo_test_" + std::to_string(getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(out_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(out_);
  }
  // Runs the Python assertions `check` with `argument` as sys.argv[1]; its
  // exit status (0: every assertion held; its traceback is in the test log).
  int runPythonCheck(const std::string& check, const fs::path& argument) const {
    const fs::path script = out_.string() + "_check.py";
    std::ofstream(script) << check;
    const int status = std::system(("/usr/bin/python3 " + script.string() + " " + argument.string()).c_str());
    fs::remove(script);
    return status;
  }
  fs::path out_;
};

TEST_F(Demo, BadArgumentsExitTwoWithTheUsage) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases{
      {{"--agents", "0"}, "--agents"},      {{"--agents", "two"}, "--agents"},
      {{"--grid", "16"}, "--grid"},         {{"--grid", "0x4"}, "--grid"},
      {{"--seed", "-1"}, "--seed"},         {{"--max-measurements", "0"}, "--max-measurements"},
      {{"--targets", "17", "--grid", "4x4"}, "--targets"},
      {{"--bogus"}, "--bogus"},             {{"--out"}, "--out"},
      {{"--sensor", "lidar"}, "--sensor"},  {{"--detector-input", "960x544"}, "--detector-input"},
      {{"--sensor", "camera", "--detector-input", "640x480"}, "--detector-input"},
      {{"--base", "gazebo"}, "--base"},     {{"--blocked", "3"}, "--blocked"},
      {{"--base", "sim", "--blocked", "4,x"}, "--blocked"},
      {{"--base", "sim", "--grid", "4x4", "--blocked", "16"}, "--blocked"},
      {{"--base", "sim", "--abort-probability", "1.5"}, "--abort-probability"},
      {{"--origin", "north"}, "--origin"},
      // Well formed but off the Earth: refused before anything starts (it
      // used to run the whole demo, then warn).
      {{"--origin", "100,0"}, "--origin 100,0: origin 100.0,0.0 is not a latitude"},
      {{"--utm", "61N,500000,0"}, "--utm 61N,500000,0"},
  };
  for (const auto& [args, flag] : cases) {
    const fs::path log = out_.string() + ".log";
    const pid_t pid = startDemo(args, log, freePort());
    EXPECT_EQ(waitDemo(pid, 30.0), 2) << args.front();
    const std::string output = readFile(log);
    EXPECT_NE(output.find("usage: scripts/demo"), std::string::npos) << output;
    EXPECT_NE(output.find(flag), std::string::npos) << output;
    fs::remove(log);
  }
}

TEST_F(Demo, SmallTeamRecoversWritesItsOutputsAndLeavesNothingBehind) {
  const int port = freePort();
  const fs::path log = out_.string() + ".log";
  const pid_t pid = startDemo({"--agents", "2", "--targets", "2", "--grid", "8x8", "--seed", "7",
                               "--max-measurements", "400", "--out", out_.string(), "--bag", "--stop-at", "recovery"},
                              log, port);
  const int rc = waitDemo(pid, 150.0);
  const std::string output = readFile(log);
  EXPECT_EQ(rc, 0) << output;
  EXPECT_NE(output.find("[demo]"), std::string::npos) << "no progress output:\n" << output;
  EXPECT_NE(output.find("targets recovered 2/2"), std::string::npos) << output;
  EXPECT_TRUE(rosProcessesOn(port).empty()) << rosProcessesOn(port).front();

  // The documented schema, exactly, with consistent values.
  const std::string check = std::string("import json, sys\n") +
                            "s = json.load(open(sys.argv[1]))\n"
                            "assert sorted(s) == sorted(['recovered', 'measurements', 'measurements_per_robot', "
                            "'agents', 'targets', 'seed', 'wall_s', 'stop_at', 'declared', 'declaring_robot', "
                            "'measurements_at_declaration', 'correct_at_declaration']), sorted(s)\n"
                            "assert s['stop_at'] == 'recovery'\n"
                            "assert s['declared'] is (s['declaring_robot'] >= 0)\n"
                            "assert s['recovered'] is True and s['agents'] == 2 and s['targets'] == 2 and s['seed'] == 7\n"
                            "assert isinstance(s['measurements'], int) and 0 < s['measurements'] <= 400\n"
                            "assert len(s['measurements_per_robot']) == 2\n"
                            "assert sum(s['measurements_per_robot']) == s['measurements']\n"
                            "assert isinstance(s['wall_s'], float) and s['wall_s'] > 0\n";
  EXPECT_EQ(runPythonCheck(check, out_ / "summary.json"), 0)
      << readFile(out_ / "summary.json");

  const std::string png = readFile(out_ / "belief.png");
  ASSERT_GT(png.size(), 8u) << "no belief.png";
  EXPECT_EQ(png.substr(1, 3), "PNG");
  const std::string bag = readFile(out_ / "run.bag");
  EXPECT_EQ(bag.substr(0, 13), "#ROSBAG V2.0\n") << "no rosbag";
  EXPECT_GT(bag.size(), 10000u);
  EXPECT_TRUE(fs::exists(out_ / "final_state.json"));
  fs::remove(log);
}

// The default end (issue 18): the run stops when the first robot's own
// belief declares the search complete (P(done) >= 1 - 0.05), and the
// summary judges the declaration against the ground truth. Lockstepped, so
// the same for the seed on any machine.
TEST_F(Demo, SmallTeamStopsAtTheFirstDeclarationAndJudgesIt) {
  const int port = freePort();
  const fs::path log = out_.string() + ".log";
  const pid_t pid = startDemo({"--agents", "2", "--targets", "2", "--grid", "8x8", "--seed", "7",
                               "--max-measurements", "400", "--out", out_.string()},
                              log, port);
  const int rc = waitDemo(pid, 150.0);
  const std::string output = readFile(log);
  EXPECT_EQ(rc, 0) << output;
  EXPECT_NE(output.find("stops at the declaration"), std::string::npos) << output;
  EXPECT_NE(output.find("declared the search complete after"), std::string::npos) << output;
  EXPECT_TRUE(rosProcessesOn(port).empty()) << rosProcessesOn(port).front();
  const std::string check = std::string("import json, sys\n") +
                            "s = json.load(open(sys.argv[1]))\n"
                            "assert s['stop_at'] == 'declaration', s\n"
                            "assert s['declared'] is True and s['declaring_robot'] in (0, 1), s\n"
                            "assert s['correct_at_declaration'] is True, s\n"
                            "assert 0 < s['measurements_at_declaration'] <= 400, s\n";
  EXPECT_EQ(runPythonCheck(check, out_ / "summary.json"), 0)
      << readFile(out_ / "summary.json");
  fs::remove(log);
}

// The README's newcomer command: RViz with the ground station's view on a
// simulated 3-robot team, on a virtual screen, shot once the search ended.
// The screenshot's pixels are judged by the ground-station test's own
// classifier (test/ground_station/test_ground_station.py): the heat map fills
// the 16x16 grid's square, robots 0 and 1 show in their colours.
TEST_F(Demo, RvizShowsTheTeamOnAVirtualScreen) {
  UNIK_REQUIRE_INPUT("/usr/bin/Xvfb", "Xvfb (scripts/setup installs xvfb)");
  UNIK_REQUIRE_INPUT("/usr/bin/rviz", "RViz (scripts/setup installs rviz)");
  const int port = freePort();
  const fs::path log = out_.string() + ".log";
  const fs::path shot = out_.string() + "_team.png";
  const pid_t pid = startDemo({"--agents", "3", "--rviz", "--screenshot", shot.string(), "--out", out_.string()},
                              log, port);
  const int rc = waitDemo(pid, 240.0);
  const std::string output = readFile(log);
  EXPECT_EQ(rc, 0) << output;
  EXPECT_NE(output.find("wrote " + shot.string()), std::string::npos) << output;
  EXPECT_TRUE(rosProcessesOn(port).empty()) << rosProcessesOn(port).front();
  const std::string check =
      std::string("import sys\n") + "sys.path.insert(0, '" + UNIK_SOURCE_DIR + "/test/ground_station')\n" +
      "from test_ground_station import classify, read_rgb, GRID_CELLS, VIEW_SCALE\n"
      "img = read_rgb(sys.argv[1])\n"
      "assert img.shape == (900, 1400, 3), img.shape\n"
      "c = classify(img)\n"
      "side = GRID_CELLS * 15.0 * VIEW_SCALE\n"
      "assert c['ramp'] > 0.5 * side * side, c\n"
      "assert c['robot0'] > 100 and c['robot1'] > 100, c\n";
  EXPECT_EQ(runPythonCheck(check, shot), 0) << output;
  fs::remove(shot);
  fs::remove(log);
}

// The real-robot path (executive_node + sim_base_node per robot), free-running:
// with blocked cells and no random aborts, every unreachable cell is a blocked
// one, no measurement is taken in one, each measurement comes from an arrival.
TEST_F(Demo, SimBaseTeamRecoversAroundBlockedCells) {
  const int port = freePort();
  const fs::path log = out_.string() + ".log";
  const pid_t pid = startDemo({"--base", "sim", "--agents", "3", "--targets", "3", "--grid", "8x8", "--seed", "2",
                               "--blocked", "5,17,40,41", "--origin", "47.3769,8.5417,10", "--out", out_.string()},
                              log, port);
  const int rc = waitDemo(pid, 200.0);
  const std::string output = readFile(log);
  EXPECT_EQ(rc, 0) << output;
  EXPECT_TRUE(rosProcessesOn(port).empty()) << rosProcessesOn(port).front();
  const std::string check = std::string("import json, sys\n") +
                            "s = json.load(open(sys.argv[1] + '/summary.json'))\n"
                            "f = json.load(open(sys.argv[1] + '/final_state.json'))\n"
                            "g = json.load(open(sys.argv[1] + '/belief.geojson'))\n"
                            "blocked = {5, 17, 40, 41}\n"
                            "assert s['recovered'] is True, s\n"
                            "assert s['executives_heard'] == 3, s\n"
                            "assert set(s['unreachable_cells']) <= blocked, s\n"
                            "assert s['arrivals'] >= s['measurements'] > 0, s\n"
                            "assert s['goals_timed_out'] == 0, s\n"
                            "sensed = [a['cell'] for r in f['robots'] for a in r['actions']]\n"
                            "assert len(sensed) == s['measurements'] and not blocked & set(sensed), sensed\n"
                            "cells = [x for x in g['features'] if x['properties']['kind'] == 'cell']\n"
                            "assert cells and all(46 < x['geometry']['coordinates'][0][0][1] < 48 for x in cells)\n";
  EXPECT_EQ(runPythonCheck(check, out_), 0)
      << readFile(out_ / "summary.json");
  fs::remove(log);
}

// The camera world with each robot's detector_node in the loop (needs the
// YOLO files of scripts/setup and opencv-doc's vtest.avi). Budget and seed
// from runs: with far sight (the camera demo's default) seed 4 recovers all 3
// targets after 4 measurements (16 s), with --tiles off after 10.
TEST_F(Demo, CameraTeamRecoversWithTheDetectorInTheLoop) {
  UNIK_REQUIRE_MODEL();
  UNIK_REQUIRE_VIDEO();
  const int port = freePort();
  const fs::path log = out_.string() + ".log";
  const pid_t pid = startDemo({"--sensor", "camera", "--detector-input", "1280x736", "--seed", "4",
                               "--max-measurements", "150", "--out", out_.string(), "--stop-at", "recovery"},
                              log, port);
  const int rc = waitDemo(pid, 300.0);
  const std::string output = readFile(log);
  EXPECT_EQ(rc, 0) << output;
  EXPECT_NE(output.find("sensor camera (YOLO input 1280x736), far sight on"), std::string::npos) << output;
  EXPECT_NE(output.find("targets recovered 3/3"), std::string::npos) << output;
  EXPECT_TRUE(rosProcessesOn(port).empty()) << rosProcessesOn(port).front();
  EXPECT_NE(readFile(out_ / "summary.json").find("\"recovered\": true"), std::string::npos);
  // The world rendered and the robots' detectors measured (their start-up lines).
  std::string logs;
  for (const auto& entry : fs::recursive_directory_iterator(out_ / "logs")) {
    if (entry.is_regular_file() && entry.path().extension() == ".log") logs += readFile(entry.path());
  }
  EXPECT_NE(logs.find("camera sensor"), std::string::npos) << "world_node was not in camera mode";
  EXPECT_NE(logs.find("detector for robot 0"), std::string::npos);
  EXPECT_NE(logs.find("detector for robot 1"), std::string::npos);
  EXPECT_EQ(logs.find("dropped the frame"), std::string::npos) << "a detector dropped a frame of the world";
  fs::remove(log);
}

TEST_F(Demo, CtrlCStopsEverythingAndExitsOne) {
  const int port = freePort();
  const fs::path log = out_.string() + ".log";
  // A search that takes minutes, interrupted as soon as it reports progress:
  // UnIK / TS-UnIK on 1024 cells with 30 targets (the robots' default, the
  // occupancy filter, recovered that in 342 measurements, 0.3 s after the
  // first progress report).
  const fs::path unik_config = fs::path(UNIK_SOURCE_DIR) / "config" / "robot" / "unik.yaml";
  const pid_t pid = startDemo({"--grid", "32x32", "--targets", "30", "--max-measurements", "1000000", "--out",
                               out_.string()},
                              log, port, {{"UNIK_DEMO_ROBOT_CONFIG", unik_config.string()}});
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (readFile(log).find("measurements ") == std::string::npos && std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_NE(readFile(log).find("measurements "), std::string::npos) << "the demo never searched:\n" << readFile(log);
  kill(-pid, SIGINT);  // what a terminal's Ctrl-C does to the foreground job
  const int rc = waitDemo(pid, 60.0);
  const std::string output = readFile(log);
  EXPECT_EQ(rc, 1) << output;
  EXPECT_NE(output.find("interrupted"), std::string::npos) << output;
  EXPECT_TRUE(rosProcessesOn(port).empty()) << rosProcessesOn(port).front();
  EXPECT_NE(readFile(out_ / "summary.json").find("\"recovered\": false"), std::string::npos);
  fs::remove(log);
}

}  // namespace
