// unik_detect as a user runs it: JSON on a real UE4 frame, usage errors
// (exit 2) and unreadable files (exit 1, a message naming the file).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

#include "test_support.hpp"

namespace unik::perception {
namespace {

struct CliRun {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

CliRun runDetect(const std::string& args) {
  const std::string command = std::string(UNIK_DETECT_EXECUTABLE) + " " + args + " 2>&1";
  CliRun run;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return run;
  std::array<char, 4096> buffer{};
  size_t n = 0;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) run.output.append(buffer.data(), n);
  const int status = pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

TEST(UnikDetectCli, JsonOnAUe4Frame) {
  UNIK_REQUIRE_MODEL();
  UNIK_REQUIRE_UE4_DATA();
  const std::string image = test::ue4File("1_2.png");
  const CliRun run = runDetect("--image " + image + " --depth " + test::ue4File("1_2.pfm") + " --json");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  // The woman 4.5 m away (config/perception/ue4_airsim_people.csv) comes first.
  EXPECT_EQ(run.output.rfind("{\"image\": \"" + image + "\", \"detections\": [{\"class\": \"person\", \"confidence\": ", 0),
            0u)
      << run.output;
  EXPECT_NE(run.output.find("\"depth_m\": 4.5"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("\"box\": ["), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("\"bearing_deg\": -2"), std::string::npos) << run.output;
  EXPECT_EQ(run.output.back(), '\n');
}

TEST(UnikDetectCli, UsageErrorsExitTwo) {
  for (const char* args : {"", "--image", "--bogus 1", "--image x.png --confidence high", "--image x.png --hfov 200",
                           "--image x.png --pfm-rows sideways", "--image x.png --input-size 100x",
                           "--image x.png --tiles maybe", "--image x.png --pitch 95"}) {
    const CliRun run = runDetect(args);
    EXPECT_EQ(run.exit_code, 2) << "args '" << args << "': " << run.output;
    EXPECT_NE(run.output.find("usage: unik_detect"), std::string::npos) << args;
  }
  const CliRun bad_size = runDetect("--image x.png --input-size 100");
  EXPECT_EQ(bad_size.exit_code, 2);
  EXPECT_NE(bad_size.output.find("multiple of 32"), std::string::npos) << bad_size.output;
}

TEST(UnikDetectCli, UnreadableFilesAreNamed) {
  const CliRun missing = runDetect("--image /nonexistent/x.png");
  EXPECT_EQ(missing.exit_code, 1) << missing.output;
  EXPECT_NE(missing.output.find("cannot read image '/nonexistent/x.png'"), std::string::npos) << missing.output;
  UNIK_REQUIRE_UE4_DATA();
  const CliRun bad_depth = runDetect("--image " + test::ue4File("1_2.png") + " --depth /nonexistent/d.pfm");
  EXPECT_EQ(bad_depth.exit_code, 1);
  EXPECT_NE(bad_depth.output.find("/nonexistent/d.pfm"), std::string::npos) << bad_depth.output;
  const CliRun no_model = runDetect("--image " + test::ue4File("1_2.png") + " --model-dir /nonexistent/models");
  EXPECT_EQ(no_model.exit_code, 1);
  EXPECT_NE(no_model.output.find("scripts/setup"), std::string::npos) << no_model.output;
}

}  // namespace
}  // namespace unik::perception
