// The camera world: sprites cut from vtest.avi, the rendered geometry against
// the pinhole model, and rendered views through the real detector to the
// action's Measurement.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include <opencv2/imgproc.hpp>

#include "test_support.hpp"
#include "unik_search/core/measurement.hpp"
#include "unik_search/perception/error.hpp"
#include "unik_search/perception/pipeline.hpp"
#include "unik_search/perception/renderer.hpp"
#include "unik_search/perception/tiling.hpp"

namespace unik::perception {
namespace {

class RendererTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::string video = SpriteLibrary::findDefaultVideo();
    if (video.empty()) return;
    SpriteLibrary sprites = SpriteLibrary::fromVideo(video);
    all_sprites_ = sprites.size();
    if (test::pathExists(test::defaultDetectorParams().weights_path)) {
      pipeline_ = std::make_unique<DetectionPipeline>(PipelineParams{});
      sprites = detectableSprites(sprites, pipeline_->detector(), RendererParams{}, 15.0, 0.5);
    }
    renderer_ = std::make_unique<CameraRenderer>(RendererParams{}, std::move(sprites));
  }
  static void TearDownTestSuite() {
    renderer_.reset();
    pipeline_.reset();
  }
  static std::unique_ptr<CameraRenderer> renderer_;
  static std::unique_ptr<DetectionPipeline> pipeline_;
  static size_t all_sprites_;
  GridGeometry grid;  // 16x16 cells of 15 m
};
std::unique_ptr<CameraRenderer> RendererTest::renderer_;
std::unique_ptr<DetectionPipeline> RendererTest::pipeline_;
size_t RendererTest::all_sprites_ = 0;

TEST_F(RendererTest, CutsPeopleOutOfThePedestrianVideo) {
  UNIK_REQUIRE_VIDEO();
  const SpriteLibrary& sprites = renderer_->sprites();
  EXPECT_GE(all_sprites_, 16u);
  EXPECT_GE(sprites.size(), 8u) << "cut-outs the detector sees as a person at 15 m";
  for (const PersonSprite& s : sprites.sprites()) {
    ASSERT_EQ(s.bgr.type(), CV_8UC3);
    ASSERT_EQ(s.alpha.size(), s.bgr.size());
    EXPECT_GE(s.bgr.rows, 60);
    EXPECT_GE(static_cast<double>(s.bgr.rows) / s.bgr.cols, 1.8) << s.source;
    EXPECT_GT(cv::mean(s.alpha)[0], 0.25) << s.source;  // mostly person, not background
  }
}

TEST_F(RendererTest, GeometryFollowsThePinholeModel) {
  UNIK_REQUIRE_VIDEO();
  const RendererParams& p = renderer_->params();
  CameraPose2D camera;
  camera.position_m = {10.0, 10.0};
  camera.yaw_rad = M_PI / 2;  // north
  // A person 20 m north of the camera, straight ahead.
  const RgbdFrame frame = renderer_->renderPeople({{{10.0, 30.0}, 0}}, camera);
  ASSERT_EQ(frame.bgr.size(), cv::Size(p.width, p.height));
  const CameraIntrinsics& k = frame.intrinsics;
  EXPECT_TRUE(std::isinf(frame.depth_m.at<float>(10, 10)));  // sky: no return
  // Flat ground: planar depth f * h / (v - cy) on every row below the horizon.
  const int v = 600;
  EXPECT_NEAR(frame.depth_m.at<float>(v, 100), k.fy * p.camera_height_m / (v - k.cy), 1e-3);
  EXPECT_NEAR(frame.depth_m.at<float>(v, 1200), frame.depth_m.at<float>(v, 100), 1e-3);
  // The person: 1.75 m tall at 20 m is fy * 1.75 / 20 = 56 px, feet on the
  // ground line of 20 m, torso at the image centre column at depth 20 m.
  const double feet_v = k.cy + k.fy * p.camera_height_m / 20.0;
  const int torso_v = static_cast<int>(feet_v - 0.6 * k.fy * p.person_height_m / 20.0);
  int person_rows = 0;
  for (int r = 0; r < p.height; ++r) {
    bool any = false;
    for (int c = 600; c < 680; ++c) any = any || std::abs(frame.depth_m.at<float>(r, c) - 20.0f) < 1e-4f;
    person_rows += any && r < feet_v - 2;
  }
  EXPECT_NEAR(person_rows, k.fy * p.person_height_m / 20.0, 6.0);
  int on_person = 0;
  for (int c = 620; c < 660; ++c) on_person += std::abs(frame.depth_m.at<float>(torso_v, c) - 20.0f) < 1e-4f;
  EXPECT_GT(on_person, 0);
}

TEST_F(RendererTest, NearerPeopleOccludeFartherOnes) {
  UNIK_REQUIRE_VIDEO();
  CameraPose2D camera;  // at the origin looking east
  const PersonPlacement far_person{{40.0, 0.0}, 1}, near_person{{15.0, 0.0}, 2};
  const RgbdFrame both = renderer_->renderPeople({far_person, near_person}, camera);
  const RgbdFrame far_only = renderer_->renderPeople({far_person}, camera);
  const RgbdFrame near_only = renderer_->renderPeople({near_person}, camera);
  // A z-buffer: every pixel shows the nearer of the two, and the near person
  // hides part of the far one.
  int hidden = 0;
  for (int r = 0; r < both.depth_m.rows; ++r) {
    for (int c = 0; c < both.depth_m.cols; ++c) {
      const float f = far_only.depth_m.at<float>(r, c), n = near_only.depth_m.at<float>(r, c);
      ASSERT_EQ(both.depth_m.at<float>(r, c), std::min(f, n)) << "pixel (" << c << ", " << r << ")";
      hidden += f == 40.0f && n == 15.0f;
    }
  }
  EXPECT_GT(hidden, 20);
  // Behind the camera nobody is drawn.
  const RgbdFrame behind = renderer_->renderPeople({{{-15.0, 0.0}, 0}}, camera);
  const RgbdFrame empty = renderer_->renderPeople({}, camera);
  EXPECT_EQ(cv::norm(behind.bgr, empty.bgr, cv::NORM_INF), 0.0);
}

// End to end: a person standing one cell (15 m) ahead of the robot, for each
// heading, is detected and the Measurement has a high y in exactly that cell
// and 0 elsewhere.
TEST_F(RendererTest, RenderedPersonAtAKnownCellIsMeasuredInThatCell) {
  UNIK_REQUIRE_VIDEO();
  UNIK_REQUIRE_MODEL();
  const struct {
    SensingAction action;
    int target;
  } views[] = {{{grid.index(8, 2), Heading::kNorth}, grid.index(8, 3)},
               {{grid.index(3, 5), Heading::kEast}, grid.index(4, 5)},
               {{grid.index(10, 12), Heading::kSouth}, grid.index(10, 11)},
               {{grid.index(12, 6), Heading::kWest}, grid.index(11, 6)}};
  for (const auto& view : views) {
    const SensingAction& action = view.action;
    const int target = view.target;
    const CameraPose2D pose = cameraPoseForAction(grid, action);
    const RgbdFrame frame = renderer_->render(grid, {target}, pose);
    const PipelineOutput out = pipeline_->process(frame.bgr, frame.depth_m, frame.intrinsics, grid, action, pose,
                                                  2, 5, nullptr);
    const Measurement& m = out.result.measurement;
    ASSERT_TRUE(validateMeasurement(m, grid, 4).ok());
    for (size_t q = 0; q < m.cells.size(); ++q) {
      if (m.cells[q] == target) {
        EXPECT_GE(m.y[q], pipeline_->params().detector.confidence_threshold) << "target cell " << target;
      } else {
        EXPECT_EQ(m.y[q], 0.0) << "cell " << m.cells[q] << " with the target in " << target;
      }
    }
  }
  // An empty view reads 0 everywhere.
  const SensingAction action{grid.index(8, 2), Heading::kNorth};
  const CameraPose2D pose = cameraPoseForAction(grid, action);
  const RgbdFrame empty = renderer_->render(grid, {}, pose);
  const PipelineOutput out = pipeline_->process(empty.bgr, empty.depth_m, empty.intrinsics, grid, action, pose,
                                                0, 0, nullptr);
  for (double y : out.result.measurement.y) EXPECT_EQ(y, 0.0);
}

// The same on an undulating field (terrain +-0.5 m): the person stands on
// the ground a little above or below the camera's, the depth places them.
TEST_F(RendererTest, RenderedPersonOnTerrainIsMeasuredInItsCell) {
  UNIK_REQUIRE_VIDEO();
  UNIK_REQUIRE_MODEL();
  RendererParams params = renderer_->params();
  params.terrain_amplitude_m = 0.5;
  params.world_seed = 3;
  const CameraRenderer renderer(params, renderer_->sprites());
  const struct {
    SensingAction action;
    int target;
  } views[] = {{{grid.index(5, 4), Heading::kNorth}, grid.index(5, 5)},
               {{grid.index(9, 9), Heading::kEast}, grid.index(10, 9)}};
  for (const auto& view : views) {
    const CameraPose2D pose = cameraPoseForAction(grid, view.action);
    const RgbdFrame frame = renderer.render(grid, {view.target}, pose);
    const PipelineOutput out = pipeline_->process(frame.bgr, frame.depth_m, frame.intrinsics, grid, view.action, pose,
                                                  0, 0, nullptr);
    const Measurement& m = out.result.measurement;
    ASSERT_TRUE(validateMeasurement(m, grid, 4).ok());
    for (size_t q = 0; q < m.cells.size(); ++q) {
      if (m.cells[q] == view.target) {
        EXPECT_GE(m.y[q], pipeline_->params().detector.confidence_threshold) << "target cell " << view.target;
      } else {
        EXPECT_EQ(m.y[q], 0.0) << "cell " << m.cells[q] << " with the target in " << view.target;
      }
    }
  }
}

// Far sight end to end: a person 3 and 4 cells ahead standing in the
// overlap of two band tiles is seen whole by both tiles (and maybe the full
// frame) and reported once.
TEST_F(RendererTest, TiledDetectionReportsAPersonOnATileBorderOnce) {
  UNIK_REQUIRE_VIDEO();
  UNIK_REQUIRE_MODEL();
  YoloDetector& detector = pipeline_->detector();
  const RendererParams& p = renderer_->params();
  const CameraIntrinsics& k = renderer_->intrinsics();
  const CameraMount mount{p.camera_height_m, 0.0};
  const TilingParams tiling;
  const cv::Rect band = horizonBand(k, mount, tiling.near_cells * grid.cell_size_m, tiling.far_cells * grid.cell_size_m,
                                    tiling.person_height_m, tiling.margin_px, tiling.ground_relief_m);
  const std::vector<cv::Rect> tiles = bandTiles(band, tiling.tile_width_px, tiling.overlap_px);
  ASSERT_GE(tiles.size(), 3u);
  // The middle of the overlap of tiles 1 and 2.
  const double u = 0.5 * (tiles[2].x + tiles[1].x + tiles[1].width);
  for (const double ahead_m : {45.0, 60.0}) {
    // CameraPose2D{} looks east; map y is to the left: u = cx - fx * y / x.
    const double lateral_m = -(u - k.cx) * ahead_m / k.fx;
    const RgbdFrame frame = renderer_->renderPeople({{{ahead_m, lateral_m}, 0}}, CameraPose2D{});
    int tiles_seeing = 0;
    for (size_t t : {size_t{1}, size_t{2}}) {
      for (const Detection& d : detector.detect(frame.bgr(tiles[t]), tileInputSize(tiles[t].size(), tiling.scale))) {
        tiles_seeing += d.box.x + tiles[t].x <= u && u <= d.box.x + tiles[t].x + d.box.width;
      }
    }
    EXPECT_EQ(tiles_seeing, 2) << "both tiles see the person " << ahead_m << " m ahead";
    // The batch that detectTiled runs gives each tile what it gives alone.
    const cv::Size input = tileInputSize(tiles[1].size(), tiling.scale);
    const std::vector<std::vector<Detection>> batch = detector.detectBatch({frame.bgr(tiles[1]), frame.bgr(tiles[2])}, input);
    ASSERT_EQ(batch.size(), 2u);
    for (size_t b = 0; b < 2; ++b) {
      const std::vector<Detection> alone = detector.detect(frame.bgr(tiles[b + 1]), input);
      ASSERT_EQ(batch[b].size(), alone.size()) << "tile " << b + 1;
      for (size_t i = 0; i < alone.size(); ++i) {
        EXPECT_EQ(batch[b][i].box, alone[i].box);
        EXPECT_NEAR(batch[b][i].confidence, alone[i].confidence, 1e-4);
      }
    }
    const TiledRun run = detectTiled(detector, frame.bgr, k, mount, grid.cell_size_m, tiling);
    int found = 0;
    for (const Detection& d : run.detections) found += d.box.x - 2 <= u && u <= d.box.x + d.box.width + 2;
    EXPECT_EQ(found, 1) << "the person " << ahead_m << " m ahead at column " << u;
    EXPECT_EQ(run.detections.size(), 1u) << "nothing else on an empty lawn";
  }
}

// The person check end to end: rendered 1.75 m people 1 and 4 cells ahead
// (full frame and tiles) stand on the ground with their boxes' tops at head
// or shoulder height, so none is refused; demanding a top 2.5 m up refuses
// them all and the measurement reads 0.
TEST_F(RendererTest, PersonCheckKeepsRenderedPeopleOnTheGround) {
  UNIK_REQUIRE_VIDEO();
  UNIK_REQUIRE_MODEL();
  PipelineParams params;
  params.tiling.enabled = true;
  params.person_check.enabled = true;
  DetectionPipeline checked(params);
  params.person_check.min_top_height_m = 2.5;
  DetectionPipeline strict(params);
  const SensingAction action{grid.index(3, 5), Heading::kEast};
  const std::vector<int> targets = {grid.index(4, 5), grid.index(7, 5)};
  const CameraPose2D pose = cameraPoseForAction(grid, action);
  const RgbdFrame frame = renderer_->render(grid, targets, pose);
  const CameraMount mount{renderer_->params().camera_height_m, 0.0};
  const PipelineOutput out =
      checked.process(frame.bgr, frame.depth_m, frame.intrinsics, grid, action, pose, mount, 0, 0, nullptr);
  EXPECT_TRUE(out.refused.empty()) << out.refused.size() << " refused, the first " << toString(out.refused[0].verdict);
  ASSERT_EQ(out.shapes.size(), out.result.placed.size());
  for (const PersonShape& shape : out.shapes) {
    ASSERT_TRUE(shape.height_m && shape.bottom_height_m);
    const double top = *shape.height_m + *shape.bottom_height_m;
    EXPECT_GE(top, 0.8) << "box top [m] above the ground, " << *shape.forward_m << " m ahead";
    EXPECT_LE(top, 2.2) << "box top [m] above the ground, " << *shape.forward_m << " m ahead";
    EXPECT_LE(std::abs(*shape.bottom_height_m), 1.2) << *shape.forward_m << " m ahead";
  }
  const Measurement& m = out.result.measurement;
  for (size_t q = 0; q < m.cells.size(); ++q) {
    const bool target = std::find(targets.begin(), targets.end(), m.cells[q]) != targets.end();
    if (target) {
      EXPECT_GE(m.y[q], params.detector.confidence_threshold) << "target cell " << m.cells[q];
    }
  }
  const PipelineOutput none =
      strict.process(frame.bgr, frame.depth_m, frame.intrinsics, grid, action, pose, mount, 0, 0, nullptr);
  EXPECT_EQ(none.refused.size(), out.result.placed.size());
  for (const RefusedDetection& r : none.refused) EXPECT_EQ(r.verdict, PersonVerdict::kTooLow);
  for (double y : none.result.measurement.y) EXPECT_EQ(y, 0.0);
}

// A person fully behind a trunk is absent from both the colour image and the
// depth map (the frame is the tree's alone, pixel for pixel), and the trunk's
// depth is its near surface, as a depth camera returns it.
TEST_F(RendererTest, PersonBehindATrunkIsAbsentFromColourAndDepth) {
  UNIK_REQUIRE_VIDEO();
  SceneryObject trunk;
  trunk.kind = SceneryObject::Kind::kTree;
  trunk.position_m = {10.0, 0.0};  // 10 m ahead of the camera at the origin looking east
  trunk.radius_m = 0.6;            // hides 2.4 m across at 20 m: more than a person's width
  trunk.height_m = 4.0;
  trunk.crown_radius_m = 1.5;
  trunk.crown_height_m = 1.5;
  trunk.colour = {45, 62, 88};
  trunk.crown_colour = {40, 100, 50};
  const PersonPlacement behind{{20.0, 0.0}, 0};
  const RgbdFrame hidden = renderer_->renderScene({behind}, {trunk}, CameraPose2D{});
  const RgbdFrame tree_only = renderer_->renderScene({}, {trunk}, CameraPose2D{});
  EXPECT_EQ(cv::norm(hidden.bgr, tree_only.bgr, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(hidden.depth_m, tree_only.depth_m, cv::NORM_INF), 0.0);
  ASSERT_EQ(hidden.visible_share.size(), 1u);
  EXPECT_EQ(hidden.visible_share[0], 0.0);
  // Without the tree the person is there and fully visible.
  const RgbdFrame open = renderer_->renderScene({behind}, {}, CameraPose2D{});
  EXPECT_GT(cv::norm(open.bgr, renderer_->renderScene({}, {}, CameraPose2D{}).bgr, cv::NORM_INF), 0.0);
  EXPECT_DOUBLE_EQ(open.visible_share[0], 1.0);
  // The trunk at the image centre, 1 m up: depth 10 m less its radius.
  const CameraIntrinsics& k = hidden.intrinsics;
  const int v = static_cast<int>(std::lround(k.cy + k.fy * (renderer_->params().camera_height_m - 1.0) / 10.0));
  EXPECT_NEAR(hidden.depth_m.at<float>(v, static_cast<int>(std::lround(k.cx))), 9.4, 0.01);
  // Moved aside, the person is partly behind the trunk: partly visible.
  const RgbdFrame half = renderer_->renderScene({{{20.0, 1.3}, 0}}, {trunk}, CameraPose2D{});
  EXPECT_GT(half.visible_share[0], 0.05);
  EXPECT_LT(half.visible_share[0], 0.95);
}

// The seeded scenery is a function of the world seed: the same objects from
// any camera, the same frames for a seed, other frames for another seed.
TEST_F(RendererTest, TreesAreDeterministicForASeed) {
  UNIK_REQUIRE_VIDEO();
  RendererParams params = renderer_->params();
  params.tree_density_per_ha = 60.0;
  params.lighting_variation = 1.0;
  params.world_seed = 5;
  const CameraRenderer a(params, renderer_->sprites()), b(params, renderer_->sprites());
  const SensingAction action{grid.index(8, 8), Heading::kEast};
  const CameraPose2D pose = cameraPoseForAction(grid, action);
  const std::vector<int> targets = {grid.index(10, 8), grid.index(12, 8), grid.index(11, 9)};
  const RgbdFrame fa = a.render(grid, targets, pose), fb = b.render(grid, targets, pose);
  EXPECT_EQ(cv::norm(fa.bgr, fb.bgr, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(fa.depth_m, fb.depth_m, cv::NORM_INF), 0.0);
  EXPECT_EQ(fa.occluded_cells, fb.occluded_cells);
  // Around two cameras 40 m apart, every object within 60 m of both is the same object.
  const std::vector<SceneryObject> here = a.scenery({100.0, 100.0}, 80.0, {}),
                                   there = a.scenery({140.0, 100.0}, 80.0, {});
  ASSERT_GT(here.size(), 50u) << "60 trees/ha and bushes, rocks, posts over 2 ha";
  int shared = 0;
  for (const SceneryObject& o : here) {
    if ((o.position_m - Eigen::Vector2d(120.0, 100.0)).norm() > 40.0) continue;
    const bool found = std::any_of(there.begin(), there.end(), [&](const SceneryObject& p) {
      return p.position_m == o.position_m && p.kind == o.kind && p.radius_m == o.radius_m &&
             p.texture_seed == o.texture_seed;
    });
    EXPECT_TRUE(found) << toString(o.kind) << " at " << o.position_m.transpose();
    ++shared;
  }
  EXPECT_GT(shared, 10);
  // Density: objects per hectare near 60 trees + 60 bushes + 30 rocks + 6 posts.
  const double per_ha = static_cast<double>(here.size()) / (M_PI * 80.0 * 80.0 / 1e4);
  EXPECT_NEAR(per_ha, 156.0, 3.0 * std::sqrt(156.0 * 2.0) / 2.0 + 10.0);
  // No object within 1 m of a person (plus its radius).
  const std::vector<PersonPlacement> people = {{{120.0, 100.0}, 0}, {{105.0, 90.0}, 1}};
  for (const SceneryObject& o : a.scenery({100.0, 100.0}, 80.0, people)) {
    for (const PersonPlacement& p : people) EXPECT_GE((o.position_m - p.position_m).norm(), o.radius_m + 1.0);
  }
  // Another seed: another world and light.
  params.world_seed = 6;
  const CameraRenderer c(params, renderer_->sprites());
  EXPECT_GT(cv::norm(c.render(grid, targets, pose).bgr, fa.bgr, cv::NORM_L1), 0.0);
  // Ground truth: a target cell is reported occluded exactly when less than half its person is seen.
  EXPECT_EQ(fa.visible_share.size(), targets.size());
  for (size_t i = 0; i < targets.size(); ++i) {
    const bool listed = std::count(fa.occluded_cells.begin(), fa.occluded_cells.end(), targets[i]) == 1;
    EXPECT_EQ(listed, fa.visible_share[i] < 0.5) << "cell " << targets[i];
  }
}

TEST_F(RendererTest, MalformedFramesAreErrorsNotCrashes) {
  UNIK_REQUIRE_VIDEO();
  UNIK_REQUIRE_MODEL();
  const SensingAction action{grid.index(8, 2), Heading::kNorth};
  const CameraPose2D pose = cameraPoseForAction(grid, action);
  const RgbdFrame frame = renderer_->render(grid, {grid.index(8, 3)}, pose);
  auto process = [&](const cv::Mat& bgr, const cv::Mat& depth, const CameraIntrinsics& k) {
    return pipeline_->process(bgr, depth, k, grid, action, pose, 0, 0, nullptr);
  };
  const CameraIntrinsics& k = frame.intrinsics;
  cv::Mat small_depth;
  cv::resize(frame.depth_m, small_depth, cv::Size(640, 360));
  EXPECT_THROW(process(frame.bgr, small_depth, k), PerceptionError);       // mismatched sizes
  EXPECT_THROW(process(cv::Mat(), frame.depth_m, k), PerceptionError);     // empty colour
  EXPECT_THROW(process(frame.bgr, cv::Mat(), k), PerceptionError);         // empty depth
  cv::Mat millimetres;
  frame.depth_m.convertTo(millimetres, CV_16UC1, 1000.0);
  EXPECT_THROW(process(frame.bgr, millimetres, k), PerceptionError);       // wrong depth encoding
  cv::Mat float_rgb;
  frame.bgr.convertTo(float_rgb, CV_32FC3);
  EXPECT_THROW(process(float_rgb, frame.depth_m, k), PerceptionError);     // wrong colour encoding
  EXPECT_THROW(process(frame.bgr, frame.depth_m, CameraIntrinsics::fromHorizontalFov(640, 360, 90.0)),
               PerceptionError);                                             // intrinsics of another size
  // All-NaN depth: the person is still detected but cannot be placed.
  const cv::Mat nan(frame.depth_m.size(), CV_32FC1, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  const PipelineOutput out = process(frame.bgr, nan, k);
  ASSERT_FALSE(out.result.placed.empty());
  EXPECT_EQ(out.result.placed[0].placement, Placement::kNoRange);
  for (double y : out.result.measurement.y) EXPECT_EQ(y, 0.0);
}

TEST(Renderer, BadParamsAndMissingVideoAreErrors) {
  RendererParams params;
  params.hfov_deg = 0.0;
  EXPECT_NE(params.validate().find("hfov"), std::string::npos);
  params = RendererParams{};
  params.tree_density_per_ha = -1.0;
  EXPECT_NE(params.validate().find("tree_density_per_ha"), std::string::npos);
  params = RendererParams{};
  params.lighting_variation = 2.0;
  EXPECT_NE(params.validate().find("lighting_variation"), std::string::npos);
  EXPECT_THROW(CameraRenderer(RendererParams{}, SpriteLibrary({})), PerceptionError);
  try {
    SpriteLibrary::fromVideo("/nonexistent/vtest.avi");
    ADD_FAILURE() << "no error";
  } catch (const PerceptionError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/vtest.avi"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace unik::perception
