// Far sight: the horizon band from ground-plane geometry (analytic rows for
// camera heights and pitches), its tiles, and the merge of detections across
// tile borders (synthetic boxes). The rendered end-to-end check is in
// test_renderer.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "unik_search/perception/cli_options.hpp"
#include "unik_search/perception/error.hpp"
#include "unik_search/perception/tiling.hpp"

namespace unik::perception {
namespace {

const double kDeg = M_PI / 180.0;

CameraIntrinsics camera1280() { return CameraIntrinsics::fromHorizontalFov(1280, 720, 90.0); }

Detection person(int x, int y, int w, int h, double confidence) {
  Detection d;
  d.class_id = 0;
  d.class_name = "person";
  d.confidence = confidence;
  d.box = cv::Rect(x, y, w, h);
  return d;
}

// The band of a 1280x720 camera `height` [m] up, pitched `pitch` [rad], by
// the tangent formula (not groundRow), margin 0: from the highest head (far
// or near: far for a camera above the heads) on ground `relief` higher to
// the nearest feet on ground `relief` lower.
cv::Rect analyticBand(const CameraIntrinsics& k, double height, double pitch, double near_forward, double far_m,
                      double relief) {
  auto row = [&](double drop, double forward) { return k.cy + k.fy * std::tan(std::atan2(drop, forward) - pitch); };
  const double top = std::min(row(height - relief - 1.75, far_m), row(height - relief - 1.75, near_forward));
  const double bottom = row(height + relief, near_forward);
  const int y0 = std::max(0, static_cast<int>(std::floor(top)));
  const int y1 = std::min(k.height, static_cast<int>(std::ceil(bottom)) + 1);
  return cv::Rect(0, y0, k.width, y1 - y0);
}

// The camera heights (1-2.5 m) and pitches (-5 to 8 deg) the band tests sweep.
std::vector<CameraMount> sweptMounts() {
  std::vector<CameraMount> mounts;
  for (const double height : {1.0, 1.8, 2.5}) {
    for (const double pitch_deg : {-5.0, 0.0, 3.0, 8.0}) mounts.push_back({height, pitch_deg * kDeg});
  }
  return mounts;
}

std::string describe(const CameraMount& m) {
  return std::to_string(m.height_m) + " m, " + std::to_string(m.pitch_rad / kDeg) + " deg";
}

TEST(Tiling, GroundRowOfALevelCameraIsFocalTimesDropOverDistance) {
  const CameraIntrinsics k = camera1280();  // fx = fy = 640, cy = 359.5
  ASSERT_DOUBLE_EQ(k.fy, 640.0);
  const CameraMount mount{1.8, 0.0};
  EXPECT_NEAR(groundRow(k, mount, 30.0, 0.0), 359.5 + 640.0 * 1.8 / 30.0, 1e-9);
  EXPECT_NEAR(groundRow(k, mount, 75.0, 1.75), 359.5 + 640.0 * 0.05 / 75.0, 1e-9);
  // A point at the camera's height is on the horizon at any distance.
  EXPECT_NEAR(groundRow(k, mount, 12.0, 1.8), 359.5, 1e-9);
  // Behind the camera: no row.
  EXPECT_TRUE(std::isnan(groundRow(k, mount, -5.0, 0.0)));
}

TEST(Tiling, GroundRowOfAPitchedCameraIsTheAngleBelowTheAxis) {
  const CameraIntrinsics k = camera1280();
  for (const double pitch_deg : {-10.0, 5.0, 20.0}) {
    for (const double height : {0.5, 1.8, 3.0}) {
      const CameraMount mount{height, pitch_deg * kDeg};
      for (const double d : {10.0, 30.0, 75.0}) {
        const double expected = k.cy + k.fy * std::tan(std::atan2(height, d) - pitch_deg * kDeg);
        EXPECT_NEAR(groundRow(k, mount, d, 0.0), expected, 1e-6) << pitch_deg << " deg, " << height << " m, " << d;
      }
    }
  }
}

TEST(Tiling, BandSpansTheFarHeadToTheNearFeetAtTheImageEdge) {
  const CameraIntrinsics k = camera1280();
  const double near_m = 30.0, far_m = 75.0;
  const cv::Rect band = horizonBand(k, CameraMount{1.8, 0.0}, near_m, far_m, 1.75, 0, 0.0);
  // Head of the farthest person (5 cells, straight ahead) at the top; feet
  // of the nearest (2 cells at the 45 deg edge: 21.2 m ahead) at the bottom.
  const double top = 359.5 + 640.0 * 0.05 / 75.0;
  const double bottom = 359.5 + 640.0 * 1.8 / (30.0 * std::cos(std::atan2(639.5, 640.0)));
  EXPECT_EQ(band.y, static_cast<int>(std::floor(top)));
  EXPECT_EQ(band.y + band.height, static_cast<int>(std::ceil(bottom)) + 1);
  EXPECT_EQ(band.x, 0);
  EXPECT_EQ(band.width, 1280);
  // The margin widens it on both sides.
  const cv::Rect wide = horizonBand(k, CameraMount{1.8, 0.0}, near_m, far_m, 1.75, 6, 0.0);
  EXPECT_EQ(wide.y, band.y - 6);
  EXPECT_EQ(wide.height, band.height + 12);
}

TEST(Tiling, BandFollowsCameraHeightAndPitch) {
  const CameraIntrinsics k = camera1280();
  const double near_m = 30.0, far_m = 75.0, near_forward = 30.0 * std::cos(std::atan2(k.cx, k.fx));
  for (const CameraMount& m : sweptMounts()) {
    EXPECT_EQ(horizonBand(k, m, near_m, far_m, 1.75, 0, 0.0),
              analyticBand(k, m.height_m, m.pitch_rad, near_forward, far_m, 0.0))
        << describe(m);
  }
  // Pitching down moves the band up the image by about fy * tan(pitch); a
  // higher camera sees the near feet lower in the image.
  const cv::Rect level = horizonBand(k, CameraMount{1.8, 0.0}, near_m, far_m, 1.75, 0, 0.0);
  const cv::Rect down = horizonBand(k, CameraMount{1.8, 5.0 * kDeg}, near_m, far_m, 1.75, 0, 0.0);
  EXPECT_NEAR(level.y - down.y, k.fy * std::tan(5.0 * kDeg), 3.0);
  const cv::Rect high = horizonBand(k, CameraMount{3.0, 0.0}, near_m, far_m, 1.75, 0, 0.0);
  EXPECT_GT(high.y + high.height, level.y + level.height + 30);
}

// The camera world's band (1.8 m, level, 2-5 cells of 15 m, margin 6): rows
// 353-420, as before ground relief existed (docs/perception/far_sight.md).
TEST(Tiling, BandWithoutReliefIsTheFlatGroundBand) {
  const CameraIntrinsics k = camera1280();
  EXPECT_EQ(horizonBand(k, CameraMount{1.8, 0.0}, 30.0, 75.0, 1.75, 6, 0.0), cv::Rect(0, 353, 1280, 68));
}

// A point `h` above ground raised by R is a point h + R above flat ground,
// i.e. h above flat ground for a camera R lower: the band with relief R holds
// the far head on ground R higher and the near feet on ground R lower, and
// is no taller than those rows.
TEST(Tiling, BandWithReliefHoldsPeopleOnRaisedAndLoweredGround) {
  const CameraIntrinsics k = camera1280();
  const double near_m = 30.0, far_m = 75.0, near_forward = 30.0 * std::cos(std::atan2(k.cx, k.fx));
  for (const CameraMount& m : sweptMounts()) {
    const cv::Rect flat = horizonBand(k, m, near_m, far_m, 1.75, 0, 0.0);
    for (const double relief : {0.25, 0.5, 0.9}) {
      const std::string what = describe(m) + ", relief " + std::to_string(relief) + " m";
      const cv::Rect band = horizonBand(k, m, near_m, far_m, 1.75, 0, relief);
      EXPECT_EQ(band & flat, flat) << what;
      const CameraMount raised{m.height_m - relief, m.pitch_rad}, lowered{m.height_m + relief, m.pitch_rad};
      for (const double row : {groundRow(k, raised, far_m, 1.75), groundRow(k, raised, near_forward, 1.75),
                               groundRow(k, lowered, near_forward, 0.0), groundRow(k, lowered, far_m, 0.0)}) {
        EXPECT_GE(row, band.y) << what;
        EXPECT_LT(row, band.y + band.height) << what;
      }
      // Tight: the highest head on raised ground and the nearest feet on
      // lowered ground are its edges.
      EXPECT_EQ(band, analyticBand(k, m.height_m, m.pitch_rad, near_forward, far_m, relief)) << what;
    }
  }
}

TEST(Tiling, BandIsEmptyWhenTheGroundIsOutOfView) {
  const CameraIntrinsics k = camera1280();  // vertical half field of view 29.3 deg
  // Looking 40 deg up: the horizon is below the image's bottom row.
  EXPECT_TRUE(horizonBand(k, CameraMount{1.8, -40.0 * kDeg}, 30.0, 75.0, 1.75, 6, 0.0).empty());
  EXPECT_TRUE(bandTiles(cv::Rect(), 320, 48).empty());
}

TEST(Tiling, TilesCoverTheBandWithTheOverlap) {
  const cv::Rect band(0, 350, 1280, 70);
  const std::vector<cv::Rect> tiles = bandTiles(band, 320, 48);
  ASSERT_EQ(tiles.size(), 5u);  // ceil((1280 - 48) / 272)
  EXPECT_EQ(tiles.front().x, 0);
  EXPECT_EQ(tiles.back().x + tiles.back().width, 1280);
  for (size_t i = 0; i < tiles.size(); ++i) {
    EXPECT_EQ(tiles[i].y, 350);
    EXPECT_EQ(tiles[i].height, 70);
    EXPECT_EQ(tiles[i].width, 320);
    if (i > 0) {
      EXPECT_GE(tiles[i - 1].x + tiles[i - 1].width - tiles[i].x, 48) << "tile " << i;
    }
  }
  // A band narrower than a tile is one tile.
  EXPECT_EQ(bandTiles(cv::Rect(0, 10, 200, 40), 320, 48), std::vector<cv::Rect>{cv::Rect(0, 10, 200, 40)});
  // The network input: enlarged and rounded up to multiples of 32.
  EXPECT_EQ(tileInputSize(cv::Size(320, 70), 3.0), cv::Size(960, 224));
  EXPECT_EQ(tileInputSize(cv::Size(10, 5), 1.0), cv::Size(32, 32));
}

TEST(Tiling, PersonStraddlingATileBorderIsReportedOnce) {
  const cv::Size image(1280, 720);
  const TilingParams params;
  const cv::Rect left(0, 350, 320, 70), right(272, 350, 320, 70);  // 48 px overlap
  // Inside the overlap: both tiles see the whole person, with boxes a pixel
  // apart (small boxes: IoU 0.4, no more than the NMS threshold).
  std::vector<TileDetections> tiles = {{left, {person(307, 365, 4, 9, 0.87)}},
                                       {right, {person(306, 365, 3, 9, 0.85)}}};
  std::vector<Detection> merged = mergeTiledDetections({}, tiles, image, 0.4, params);
  ASSERT_EQ(merged.size(), 1u);
  EXPECT_DOUBLE_EQ(merged[0].confidence, 0.87);
  // Across the left tile's right side: cut there (its box ends at the side),
  // whole in the right tile; the full frame found it too, a little larger.
  tiles = {{left, {person(312, 360, 8, 30, 0.90)}}, {right, {person(312, 360, 14, 30, 0.80)}}};
  merged = mergeTiledDetections({person(311, 358, 16, 34, 0.30)}, tiles, image, 0.4, params);
  ASSERT_EQ(merged.size(), 1u);
  EXPECT_DOUBLE_EQ(merged[0].confidence, 0.80) << "the cut box is dropped, the whole one kept";
  // Two people side by side in the overlap stay two.
  tiles = {{left, {person(280, 365, 5, 12, 0.7), person(300, 365, 5, 12, 0.6)}},
           {right, {person(280, 365, 5, 12, 0.65), person(300, 366, 5, 12, 0.62)}}};
  merged = mergeTiledDetections({}, tiles, image, 0.4, params);
  ASSERT_EQ(merged.size(), 2u);
  EXPECT_DOUBLE_EQ(merged[0].confidence, 0.7);
  EXPECT_DOUBLE_EQ(merged[1].confidence, 0.62);
  // A box at the image's own left border is not "cut by a tile".
  merged = mergeTiledDetections({}, {{left, {person(0, 365, 5, 12, 0.5)}}}, image, 0.4, params);
  EXPECT_EQ(merged.size(), 1u);
  // Another class is never suppressed by a person.
  Detection dog = person(306, 365, 4, 9, 0.5);
  dog.class_id = 16;
  merged = mergeTiledDetections({dog}, {{left, {person(307, 365, 4, 9, 0.87)}}}, image, 0.4, params);
  EXPECT_EQ(merged.size(), 2u);
}

TEST(Tiling, ParametersAreValidated) {
  TilingParams p;
  EXPECT_EQ(p.validate(), "");
  p.far_cells = 1.0;
  EXPECT_NE(p.validate().find("near_cells"), std::string::npos);
  p = TilingParams{};
  p.overlap_px = 400;
  EXPECT_NE(p.validate().find("overlap_px"), std::string::npos);
  p = TilingParams{};
  p.scale = 0.5;
  EXPECT_NE(p.validate().find("scale"), std::string::npos);
  for (const double bad : {-0.1, std::nan(""), HUGE_VAL}) {
    p = TilingParams{};
    p.ground_relief_m = bad;
    EXPECT_NE(p.validate().find("ground_relief_m"), std::string::npos) << bad;
  }
  // The relief must be below the camera: ground raised that much is level
  // with the optical centre.
  p = TilingParams{};
  p.ground_relief_m = 1.7;
  EXPECT_EQ(p.validate(CameraMount{1.8, 0.0}), "");
  p.ground_relief_m = 1.8;
  EXPECT_EQ(p.validate(), "");
  EXPECT_NE(p.validate(CameraMount{1.8, 0.0}).find("ground_relief_m"), std::string::npos);
  EXPECT_NE(p.validate(CameraMount{1.8, 0.0}).find("camera height"), std::string::npos);
  p.scale = 0.5;
  EXPECT_NE(p.validate(CameraMount{1.8, 0.0}).find("scale"), std::string::npos);
}

TEST(Tiling, CommandLineGroundReliefIsCheckedAndDefaultsToTheTerrain) {
  TilingParams tiling;
  EXPECT_EQ(parseGroundReliefOption("0.5", &tiling), "");
  EXPECT_EQ(tiling.ground_relief_m, 0.5);
  for (const char* bad : {"", "abc", "-0.5", "nan", "inf", "0.5m"}) {
    TilingParams t;
    const std::string e = parseGroundReliefOption(bad, &t);
    EXPECT_NE(e.find("--ground-relief"), std::string::npos) << bad << ": " << e;
    EXPECT_EQ(t.ground_relief_m, 0.0) << bad;
  }
  RendererParams world;
  EXPECT_EQ(renderedGroundRelief(world), 0.0);
  world.terrain_amplitude_m = 0.5;
  EXPECT_EQ(renderedGroundRelief(world), 0.5);
  // What the tools do with it: the terrain's amplitude unless given, then
  // checked against the rendered camera's height (1.8 m by default).
  TilingParams defaulted, given;
  EXPECT_EQ(settleRenderedGroundRelief(false, world, &defaulted), "");
  EXPECT_EQ(defaulted.ground_relief_m, 0.5);
  given.ground_relief_m = 1.0;
  EXPECT_EQ(settleRenderedGroundRelief(true, world, &given), "");
  EXPECT_EQ(given.ground_relief_m, 1.0);
  given.ground_relief_m = 1.8;
  const std::string e = settleRenderedGroundRelief(true, world, &given);
  EXPECT_EQ(e.rfind("--ground-relief: ", 0), 0u) << e;
  EXPECT_NE(e.find("camera height"), std::string::npos) << e;
}

}  // namespace
}  // namespace unik::perception
