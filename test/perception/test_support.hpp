#pragma once
// Where the perception tests find their inputs, and the rule for inputs that
// live outside the repository: missing under CI (CI=true) is a failure,
// elsewhere the test is skipped with a message saying what to install.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstdlib>
#include <string>

#include "unik_search/core/action.hpp"
#include "unik_search/core/grid.hpp"
#include "unik_search/perception/detector.hpp"
#include "unik_search/perception/renderer.hpp"

namespace unik::perception::test {

inline bool pathExists(const std::string& path) {
  struct stat st {};
  return !path.empty() && ::stat(path.c_str(), &st) == 0;
}

inline bool underCi() {
  const char* ci = std::getenv("CI");
  return ci != nullptr && std::string(ci) == "true";
}

// ../shared/data/ue4_airsim from the project root.
inline std::string ue4Dir() { return std::string(UNIK_SOURCE_DIR) + "/../shared/data/ue4_airsim"; }
inline std::string ue4File(const std::string& name) { return ue4Dir() + "/" + name; }
inline std::string sourceFile(const std::string& relative) { return std::string(UNIK_SOURCE_DIR) + "/" + relative; }
inline DetectorParams defaultDetectorParams() { return DetectorParams::yoloV3Tiny(defaultModelDir()); }

// An action standing next to `target` (one cell away along a heading) that
// sees it, or none.
inline bool actionNextTo(const unik::GridGeometry& grid, int target, unik::SensingAction* action) {
  const int tx = target % grid.width, ty = target / grid.width;
  const struct {
    int dx, dy;
    unik::Heading heading;
  } options[] = {{0, -1, unik::Heading::kNorth}, {-1, 0, unik::Heading::kEast}, {0, 1, unik::Heading::kSouth},
                 {1, 0, unik::Heading::kWest}};
  for (const auto& o : options) {
    if (!grid.contains(tx + o.dx, ty + o.dy)) continue;
    *action = unik::SensingAction{grid.index(tx + o.dx, ty + o.dy), o.heading};
    return true;
  }
  return false;
}

}  // namespace unik::perception::test

// Fails under CI, skips elsewhere, when `path` is absent.
#define UNIK_REQUIRE_INPUT(path, what_and_how)                                              \
  do {                                                                                      \
    if (!::unik::perception::test::pathExists(path)) {                                      \
      if (::unik::perception::test::underCi()) {                                            \
        FAIL() << (what_and_how) << " missing at " << (path) << " (CI=true: required)";     \
      } else {                                                                              \
        GTEST_SKIP() << (what_and_how) << " missing at " << (path) << "; skipping";         \
      }                                                                                     \
    }                                                                                       \
  } while (0)

#define UNIK_REQUIRE_UE4_DATA()                                                             \
  UNIK_REQUIRE_INPUT(::unik::perception::test::ue4File("0_0.pfm"),                          \
                     "the UE4/AirSim images (../shared/data/ue4_airsim beside the project)")

#define UNIK_REQUIRE_MODEL()                                                                \
  UNIK_REQUIRE_INPUT(::unik::perception::test::defaultDetectorParams().weights_path,       \
                     "the YOLOv3-tiny model (run scripts/setup)")

#define UNIK_REQUIRE_VIDEO()                                                                \
  UNIK_REQUIRE_INPUT(::unik::perception::SpriteLibrary::findDefaultVideo().empty()          \
                         ? std::string("/usr/share/doc/opencv-doc/examples/data/vtest.avi") \
                         : ::unik::perception::SpriteLibrary::findDefaultVideo(),           \
                     "the pedestrian video vtest.avi (Debian package opencv-doc)")
