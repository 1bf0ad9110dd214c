// The rendered world's terrain: the seeded height field, the ground's depth
// against the analytic ray / height-field intersection, people and scenery
// standing on the local ground, and amplitude 0 drawing the flat world of
// before, bit for bit. A synthetic person: no video, no network (the
// detection on terrain is in test_renderer.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "test_support.hpp"
#include "unik_search/perception/cli_options.hpp"
#include "unik_search/perception/error.hpp"
#include "unik_search/core/grid.hpp"
#include "unik_search/core/rng.hpp"
#include "unik_search/core/scenery.hpp"
#include "unik_search/perception/renderer.hpp"
#include "unik_search/perception/terrain.hpp"
#include "unik_search/perception/tiling.hpp"

namespace unik::perception {
namespace {

// A 40x100 px person-shaped block: a magenta body whose colour varies with
// the row (so resizing shows), alpha 1 inside, 0 in a 2 px border.
SpriteLibrary syntheticPeople() {
  PersonSprite s;
  s.bgr.create(100, 40, CV_8UC3);
  s.alpha = cv::Mat::zeros(100, 40, CV_32FC1);
  for (int r = 0; r < 100; ++r) {
    for (int c = 0; c < 40; ++c) {
      s.bgr.at<cv::Vec3b>(r, c) = cv::Vec3b(static_cast<uint8_t>(200 + r / 4), 20, static_cast<uint8_t>(210 - r / 5));
      if (r >= 2 && r < 98 && c >= 2 && c < 38) s.alpha.at<float>(r, c) = 1.0f;
    }
  }
  s.source = "synthetic";
  return SpriteLibrary({s});
}

// FNV-1a over the colour and depth bytes of a frame.
uint64_t frameHash(const RgbdFrame& f) {
  uint64_t h = 1469598103934665603ULL;
  auto add = [&h](const cv::Mat& m) {
    for (int r = 0; r < m.rows; ++r) {
      const uint8_t* p = m.ptr<uint8_t>(r);
      for (size_t i = 0; i < m.cols * m.elemSize(); ++i) h = (h ^ p[i]) * 1099511628211ULL;
    }
  };
  add(f.bgr);
  add(f.depth_m);
  return h;
}

// With amplitude 0 the renderer draws the world it drew before terrain
// existed: this hash is of the frame main's renderer (commit 3858616) drew
// for the same scene (trees, bushes, rocks, posts, varied light, people).
TEST(Terrain, AmplitudeZeroDrawsTheFlatWorldOfBefore) {
  RendererParams params;
  params.tree_density_per_ha = 60.0;
  params.lighting_variation = 1.0;
  params.world_seed = 3;
  const CameraRenderer renderer(params, syntheticPeople());
  const GridGeometry grid;
  const CameraPose2D pose = cameraPoseForAction(grid, {grid.index(8, 8), Heading::kEast});
  const RgbdFrame frame = renderer.render(grid, {grid.index(9, 8), grid.index(10, 8), grid.index(11, 9)}, pose);
  EXPECT_EQ(frameHash(frame), 0xb4a943370e4ec35cULL);
}


TEST(Terrain, HeightFieldIsDeterministicPerSeedAndWithinTheAmplitude) {
  const double a = 0.5;
  const TerrainHeightField field(a, 3), same(a, 3), other(a, 4), flat(0.0, 3);
  EXPECT_TRUE(flat.flat());
  EXPECT_FALSE(field.flat());
  double lowest = 0.0, highest = 0.0, max_slope = 0.0;
  int differ = 0;
  for (double x = -200.0; x <= 200.0; x += 2.5) {
    for (double y = -200.0; y <= 200.0; y += 2.5) {
      const Eigen::Vector2d p(x, y);
      const double h = field.height(p);
      ASSERT_EQ(h, same.height(p));
      ASSERT_EQ(flat.height(p), 0.0);
      ASSERT_EQ(flat.gradient(p), Eigen::Vector2d::Zero());
      ASSERT_LE(std::abs(h), a);
      differ += std::abs(h - other.height(p)) > 0.05;
      lowest = std::min(lowest, h);
      highest = std::max(highest, h);
      max_slope = std::max(max_slope, field.gradient(p).norm());
    }
  }
  // It undulates by most of the amplitude, and another seed is another terrain.
  EXPECT_GT(highest, 0.5 * a);
  EXPECT_LT(lowest, -0.5 * a);
  EXPECT_GT(differ, 161 * 161 / 2);
  // Gentle: slopes of a few per cent (sum of weight * 2 pi / wavelength,
  // wavelengths 20-80 m), and the gradient is the height's derivative.
  EXPECT_LT(max_slope, a * 2.0 * M_PI / TerrainHeightField::kMinWavelengthM);
  EXPECT_GT(max_slope, 0.02);
  for (const auto& w : field.waves()) {
    EXPECT_GE(2.0 * M_PI / w.k.norm(), TerrainHeightField::kMinWavelengthM - 1e-9);
    EXPECT_LE(2.0 * M_PI / w.k.norm(), TerrainHeightField::kMaxWavelengthM + 1e-9);
  }
  const Eigen::Vector2d p(12.3, -45.6);
  const double e = 1e-4;
  EXPECT_NEAR(field.gradient(p).x(), (field.height(p + Eigen::Vector2d(e, 0)) - field.height(p - Eigen::Vector2d(e, 0))) / (2 * e), 1e-7);
  EXPECT_NEAR(field.gradient(p).y(), (field.height(p + Eigen::Vector2d(0, e)) - field.height(p - Eigen::Vector2d(0, e))) / (2 * e), 1e-7);
}

// The planar depth where the ray through (u, v) first meets the height
// field, found independently of the renderer: a march in steps of 0.05 % of
// the depth from where the ray is down to the highest crest, then bisection.
double analyticGroundDepth(const TerrainHeightField& field, const CameraPose2D& camera, double eye_m,
                           const CameraIntrinsics& k, double u, double v) {
  const Eigen::Vector2d forward(std::cos(camera.yaw_rad), std::sin(camera.yaw_rad));
  const Eigen::Vector2d right(std::sin(camera.yaw_rad), -std::cos(camera.yaw_rad));
  const Eigen::Vector2d direction = forward + ((u - k.cx) / k.fx) * right;
  const double drop = (v - k.cy) / k.fy;
  auto above = [&](double t) { return eye_m - drop * t - field.height(camera.position_m + t * direction); };
  double lo = 0.999 * (eye_m - field.amplitude()) / drop;
  double hi = lo;
  while (above(hi) > 0.0) {
    lo = hi;
    hi *= 1.0005;
  }
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (above(mid) > 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

RendererParams terrainParams() {
  RendererParams params;
  params.terrain_amplitude_m = 0.5;
  params.world_seed = 3;
  return params;
}

// Colour and depth of the ground follow the height field: each ground
// pixel's depth is the analytic ray / height-field intersection, the sky
// starts where the depth has no return, and the shading changes with the
// slope.
TEST(Terrain, GroundDepthIsTheRayHeightFieldIntersection) {
  const CameraRenderer renderer(terrainParams(), syntheticPeople());
  RendererParams flat_params = terrainParams();
  flat_params.terrain_amplitude_m = 0.0;
  const CameraRenderer flat(flat_params, syntheticPeople());
  const CameraPose2D camera{{37.0, -12.0}, 0.7};
  const RgbdFrame frame = renderer.renderPeople({}, camera);
  const RgbdFrame level = flat.renderPeople({}, camera);
  const CameraIntrinsics& k = frame.intrinsics;
  const double eye_m = renderer.terrain().height(camera.position_m) + renderer.params().camera_height_m;
  int checked = 0, off_a_little = 0;
  double worst = 0.0;
  for (int v = static_cast<int>(std::ceil(k.cy)); v < k.height; v += 7) {
    for (int u = 3; u < k.width; u += 61) {
      const double depth = frame.depth_m.at<float>(v, u);
      ASSERT_TRUE(std::isfinite(depth)) << "every ray below the horizon meets the ground, (" << u << ", " << v << ")";
      if (depth > 150.0) continue;
      const double exact = analyticGroundDepth(renderer.terrain(), camera, eye_m, k, u, v);
      // Within the pixel: between the depths its upper and lower edges see.
      const double upper = analyticGroundDepth(renderer.terrain(), camera, eye_m, k, u, v - 0.5);
      const double lower = analyticGroundDepth(renderer.terrain(), camera, eye_m, k, u, v + 0.5);
      EXPECT_LE(depth, upper * (1 + 1e-6)) << "(" << u << ", " << v << ") exact " << exact;
      EXPECT_GE(depth, lower * (1 - 1e-6)) << "(" << u << ", " << v << ") exact " << exact;
      const double relative = std::abs(depth - exact) / exact;
      worst = std::max(worst, relative);
      off_a_little += relative > 1e-3;
      ++checked;
    }
  }
  EXPECT_GT(checked, 500);
  EXPECT_LE(off_a_little, checked / 100) << "worst relative error " << worst;
  // Rows above the horizon are sky in colour and depth; the ground is not
  // where the flat world's is.
  for (int u = 0; u < k.width; u += 50) {
    EXPECT_TRUE(std::isinf(frame.depth_m.at<float>(static_cast<int>(std::floor(k.cy)), u)));
    EXPECT_EQ(frame.bgr.at<cv::Vec3b>(10, u), level.bgr.at<cv::Vec3b>(10, u));
  }
  EXPECT_GT(cv::norm(frame.depth_m(cv::Rect(0, 400, k.width, 300)), level.depth_m(cv::Rect(0, 400, k.width, 300)),
                     cv::NORM_INF),
            0.05);
  EXPECT_GT(cv::norm(frame.bgr, level.bgr, cv::NORM_L1), 0.0);
  // Deterministic for the seed.
  const RgbdFrame again = CameraRenderer(terrainParams(), syntheticPeople()).renderPeople({}, camera);
  EXPECT_EQ(frameHash(again), frameHash(frame));
}

// The lowest row of a person (or a post) is where the ground under them
// is seen: it moves with the local ground height.
TEST(Terrain, PeopleAndSceneryStandOnTheLocalGround) {
  const CameraRenderer renderer(terrainParams(), syntheticPeople());
  const TerrainHeightField& field = renderer.terrain();
  RendererParams flat_params = terrainParams();
  flat_params.terrain_amplitude_m = 0.0;
  const CameraRenderer flat(flat_params, syntheticPeople());
  const CameraIntrinsics& k = renderer.intrinsics();
  const double distance = 15.0;
  // A camera looking east at a person 15 m ahead on ground at least 0.2 m
  // above or below the camera's (the first such place along y).
  CameraPose2D camera;
  for (double y = 0.0; y < 500.0; y += 1.0) {
    camera.position_m = {0.0, y};
    if (std::abs(field.height({distance, y}) - field.height(camera.position_m)) > 0.2) break;
  }
  const Eigen::Vector2d feet = camera.position_m + Eigen::Vector2d(distance, 0.0);
  const double rise = field.height(feet) - field.height(camera.position_m);
  ASSERT_GT(std::abs(rise), 0.2);
  const int u = static_cast<int>(std::lround(k.cx));
  auto lowestRowAt = [&](const RgbdFrame& f, float depth) {
    int lowest = -1;
    for (int v = 0; v < k.height; ++v) {
      if (f.depth_m.at<float>(v, u) == depth) lowest = v;
    }
    return lowest;
  };
  const RgbdFrame on_terrain = renderer.renderPeople({{feet, 0}}, camera);
  const RgbdFrame on_flat = flat.renderPeople({{feet, 0}}, camera);
  const double eye_above_feet = renderer.params().camera_height_m - rise;
  const int feet_row = lowestRowAt(on_terrain, static_cast<float>(distance));
  const int flat_feet_row = lowestRowAt(on_flat, static_cast<float>(distance));
  // The sprite's bottom row is the one just above the ground line.
  EXPECT_NEAR(feet_row, k.cy + k.fy * eye_above_feet / distance - 1.0, 1.5) << "rise " << rise;
  EXPECT_NEAR(flat_feet_row, k.cy + k.fy * renderer.params().camera_height_m / distance - 1.0, 1.5);
  EXPECT_NEAR(flat_feet_row - feet_row, k.fy * rise / distance, 2.0);
  // Just below the feet the ground is at the person's distance, as in the
  // depth map a camera would return.
  EXPECT_NEAR(on_terrain.depth_m.at<float>(feet_row + 2, u), distance, 0.05 * distance);
  EXPECT_EQ(on_terrain.bgr.at<cv::Vec3b>(feet_row - 10, u)[1], 20) << "the person's colour";
  // A post stands on the same ground.
  SceneryObject post;
  post.kind = SceneryObject::Kind::kPost;
  post.position_m = feet;
  post.radius_m = 0.1;
  post.height_m = 1.2;
  post.colour = {70, 95, 115};
  const RgbdFrame with_post = renderer.renderScene({}, {post}, camera);
  int post_bottom = -1;
  for (int v = 0; v < k.height; ++v) {
    if (std::abs(with_post.depth_m.at<float>(v, u) - (distance - post.radius_m)) < 1e-3) post_bottom = v;
  }
  EXPECT_NEAR(post_bottom, k.cy + k.fy * eye_above_feet / distance, 2.0);
}

// Far sight on terrain: a person 2 cells away at the image's side, on
// ground 0.35-0.5 m above the camera's, shows its head above the band for
// flat ground (whose tiles would cut it) and stands inside the band for the
// world's relief (unik_render's and unik_calibrate's default).
TEST(Terrain, PersonOnRaisedGroundIsInsideTheReliefBand) {
  const CameraRenderer renderer(terrainParams(), syntheticPeople());
  const TerrainHeightField& field = renderer.terrain();
  const CameraIntrinsics& k = renderer.intrinsics();
  const TilingParams tiling;
  const double cell_m = 15.0, relief = renderedGroundRelief(renderer.params());
  const CameraMount mount{renderer.params().camera_height_m, 0.0};
  auto band = [&](double r) {
    return horizonBand(k, mount, tiling.near_cells * cell_m, tiling.far_cells * cell_m, tiling.person_height_m,
                       tiling.margin_px, r);
  };
  const cv::Rect flat = band(0.0), relief_band = band(relief);
  // Looking east (map y to the left): 2 cells away, 40 deg to the left.
  const Eigen::Vector2d offset = 2.0 * cell_m * Eigen::Vector2d(std::cos(40.0 * M_PI / 180.0), std::sin(40.0 * M_PI / 180.0));
  CameraPose2D camera;
  double rise = 0.0;
  for (double y = 0.0; y < 5000.0; y += 1.0) {
    camera.position_m = {0.0, y};
    rise = field.height(camera.position_m + offset) - field.height(camera.position_m);
    if (rise >= 0.35 && rise <= relief) break;
  }
  ASSERT_GE(rise, 0.35);
  ASSERT_LE(rise, relief);
  const RgbdFrame frame = renderer.renderPeople({{camera.position_m + offset, 0}}, camera);
  const int u = static_cast<int>(std::lround(k.cx - k.fx * offset.y() / offset.x()));
  int top = -1, bottom = -1;
  for (int v = 0; v < k.height; ++v) {
    if (frame.depth_m.at<float>(v, u) == static_cast<float>(offset.x())) {
      if (top < 0) top = v;
      bottom = v;
    }
  }
  ASSERT_GE(top, 0) << "the person is seen";
  EXPECT_LT(top, flat.y) << "rise " << rise;
  EXPECT_GE(top, relief_band.y) << "rise " << rise;
  EXPECT_LT(bottom, relief_band.y + relief_band.height) << "rise " << rise;
}

// Why unik_render's and unik_calibrate's band relief is the amplitude A and
// not the bound 2A: the ground 2-5 cells from a camera at a cell centre
// (16x16 cells of 15 m, each heading, +-45 deg) is within A of the camera's
// ground for all but a few per cent of the points (97.4-98.4 % at seeds 1-3),
// and never more than 2A off.
TEST(Terrain, GroundTwoToFiveCellsAwayIsMostlyWithinTheAmplitudeOfTheCamera) {
  for (const uint64_t seed : {1u, 2u, 3u}) {
    const TerrainHeightField field(0.5, seed);
    int within = 0, points = 0;
    double largest = 0.0;
    for (int cx = 0; cx < 16; ++cx) {
      for (int cy = 0; cy < 16; ++cy) {
        const Eigen::Vector2d camera(7.5 + 15.0 * cx, 7.5 + 15.0 * cy);
        const double ground = field.height(camera);
        for (int heading = 0; heading < 4; ++heading) {
          for (int bearing_deg = -45; bearing_deg <= 45; bearing_deg += 5) {
            const double a = heading * M_PI / 2.0 + bearing_deg * M_PI / 180.0;
            for (double range = 30.0; range <= 75.0; range += 3.0) {
              const double d = std::abs(field.height(camera + range * Eigen::Vector2d(std::cos(a), std::sin(a))) - ground);
              within += d <= 0.5;
              ++points;
              largest = std::max(largest, d);
            }
          }
        }
      }
    }
    EXPECT_GT(static_cast<double>(within) / points, 0.95) << "seed " << seed;
    EXPECT_LE(largest, 1.0) << "seed " << seed;
  }
}

// The renderer's ground truth against unik_core's line of sight on the
// same world: per person, visible_share (the share of its pixels nothing
// nearer hides) against Occluders::columnVisibility at its feet, through
// the scenery the renderer drew and over its terrain, at 50 and 150
// trees/ha, flat and on 0.5 m terrain, people 1-5 cells (15-75 m) away at
// bearings -30, 0 and 30 deg. The line of sight samples a person as 5 x 8
// points and treats foliage as solid, the renderer counts pixels and opens
// leaf gaps: they agree on average (mean absolute error <= 0.1, issue 21's
// bar for a row's visibility), not pixel for pixel.
TEST(Terrain, LineOfSightAgreesWithTheRenderedVisibleShare) {
  ColumnSampling sampling;
  sampling.person_width_m = 0.36 * kPersonHeightM;  // the synthetic person's opaque 36 of 100 px across
  for (const double trees : {50.0, 150.0}) {
    for (const double amplitude : {0.0, 0.5}) {
      RendererParams params;
      params.width = 640;
      params.height = 360;
      params.tree_density_per_ha = trees;
      params.terrain_amplitude_m = amplitude;
      params.world_seed = 21;
      const CameraRenderer renderer(params, syntheticPeople());
      Rng rng(deriveSeed(4, static_cast<uint64_t>(trees), static_cast<uint64_t>(amplitude * 10)));
      double total_error = 0.0;
      int people_seen = 0, partly = 0, disagree_on_half = 0;
      for (int view = 0; view < 12; ++view) {
        const CameraPose2D camera{{300.0 * rng.uniform(), 300.0 * rng.uniform()}, 2.0 * M_PI * rng.uniform()};
        std::vector<PersonPlacement> people;
        for (const double bearing_deg : {-30.0, 0.0, 30.0}) {
          const double yaw = camera.yaw_rad + bearing_deg * M_PI / 180.0;
          const double distance = 15.0 + 60.0 * rng.uniform();
          people.push_back({camera.position_m + distance * Eigen::Vector2d(std::cos(yaw), std::sin(yaw)), 0});
        }
        const std::vector<SceneryObject> scenery = renderer.scenery(camera.position_m, params.scenery_radius_m, people);
        const RgbdFrame frame = renderer.renderScene(people, scenery, camera);
        const Occluders occluders(renderer.terrain(), scenery, sampling);
        for (size_t i = 0; i < people.size(); ++i) {
          const double rendered = frame.visible_share[i];
          const double line_of_sight = occluders.columnVisibility(camera.position_m, people[i].position_m);
          total_error += std::abs(rendered - line_of_sight);
          disagree_on_half += (rendered < 0.5) != (line_of_sight < 0.5);
          partly += line_of_sight < 1.0;
          ++people_seen;
        }
      }
      const double mean_error = total_error / people_seen;
      std::printf("trees %.0f/ha terrain %.1f m: %d people, %d not fully seen by the line of sight, mean |error| "
                  "%.3f, %d disagree on half visible\n",
                  trees, amplitude, people_seen, partly, mean_error, disagree_on_half);
      EXPECT_LE(mean_error, 0.1) << "trees " << trees << " terrain " << amplitude;
      if (trees >= 150.0) {
        EXPECT_GT(partly, 3) << "a forest hides someone";
      }
    }
  }
}

TEST(Terrain, CommandLineAmplitudeIsChecked) {
  RendererParams params;
  EXPECT_EQ(parseSceneryOption("--terrain", "0.5", &params), "");
  EXPECT_EQ(params.terrain_amplitude_m, 0.5);
  for (const char* bad : {"abc", "", "-0.1", "nan", "2.5", "1.0"}) {  // 1.0: not below half the 1.8 m camera
    RendererParams p;
    const std::string e = parseSceneryOption("--terrain", bad, &p);
    EXPECT_NE(e.find("--terrain"), std::string::npos) << bad << ": " << e;
  }
  params.terrain_amplitude_m = 1.0;
  EXPECT_NE(params.validate().find("terrain_amplitude_m"), std::string::npos);
  EXPECT_THROW(CameraRenderer(params, syntheticPeople()), PerceptionError);
}

}  // namespace
}  // namespace unik::perception
