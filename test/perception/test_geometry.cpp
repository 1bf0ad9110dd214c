// Camera geometry, the box depth statistic and detection -> cell ->
// Measurement, against analytic values and the core's conventions.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "unik_search/core/action.hpp"
#include "unik_search/core/measurement.hpp"
#include "unik_search/core/rng.hpp"
#include "unik_search/perception/camera.hpp"
#include "unik_search/perception/depth.hpp"
#include "unik_search/perception/error.hpp"
#include "unik_search/perception/measurement_builder.hpp"

namespace unik::perception {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

TEST(Camera, NinetyDegreeFovIntrinsics) {
  const CameraIntrinsics k = CameraIntrinsics::fromHorizontalFov(1280, 720, 90.0);
  EXPECT_NEAR(k.fx, 640.0, 1e-9);
  EXPECT_NEAR(k.fy, 640.0, 1e-9);
  EXPECT_DOUBLE_EQ(k.cx, 639.5);
  EXPECT_DOUBLE_EQ(k.cy, 359.5);
  EXPECT_TRUE(k.validate().empty());
  EXPECT_NEAR(k.bearingRad(639.5), 0.0, 1e-12);
  // Left edge of the image is +45 deg (CCW), the right edge -45 deg.
  EXPECT_NEAR(k.bearingRad(-0.5) * 180.0 / M_PI, 45.0, 1e-9);
  EXPECT_NEAR(k.bearingRad(1279.5) * 180.0 / M_PI, -45.0, 1e-9);
}

TEST(Camera, GroundRangeFromPlanarAndEuclideanDepth) {
  const CameraIntrinsics k = CameraIntrinsics::fromHorizontalFov(1280, 720, 90.0);
  // A point 10 m ahead, 10 m to the right: planar depth 10, range sqrt(200).
  const double u = k.cx + k.fx * 1.0;
  EXPECT_NEAR(k.groundRange(u, k.cy, 10.0, DepthKind::kPlanar), std::sqrt(200.0), 1e-9);
  EXPECT_NEAR(k.groundRange(u, k.cy, std::sqrt(200.0), DepthKind::kEuclidean), std::sqrt(200.0), 1e-9);
  // 2 m below the optical axis at 10 m planar: Euclidean sqrt(204), ground 10.
  const double v = k.cy + k.fy * 0.2;
  EXPECT_NEAR(k.groundRange(k.cx, v, std::sqrt(104.0), DepthKind::kEuclidean), 10.0, 1e-9);
  CameraIntrinsics bad = k;
  bad.fx = 0.0;
  EXPECT_NE(bad.validate().find("focal"), std::string::npos);
}

// A 40x100 px box: background at 40 m, a T-posed person at 12 m covering a
// thin body column and the arms (a minority of the box), ground nearer than
// the person below the feet.
cv::Mat personScene(cv::Rect* box) {
  cv::Mat depth(200, 200, CV_32FC1, cv::Scalar(40.0f));
  *box = cv::Rect(80, 50, 40, 100);
  depth(cv::Rect(96, 50, 8, 90)).setTo(12.0f);    // head, body, legs
  depth(cv::Rect(80, 70, 40, 4)).setTo(12.2f);    // arms
  depth(cv::Rect(80, 140, 40, 10)).setTo(11.0f);  // ground in front of the feet
  return depth;
}

TEST(BoxDepth, FindsThePersonNotTheBackgroundOrTheGround) {
  cv::Rect box;
  const cv::Mat depth = personScene(&box);
  const auto d = boxDepth(depth, box, BoxDepthParams{});
  ASSERT_TRUE(d.has_value());
  EXPECT_NEAR(*d, 12.0, 0.21);
  // A plain median of the box would be the background.
  BoxDepthParams median;
  median.near_percentile = 0.5;
  median.cluster_tolerance_m = 0.0;
  median.cluster_tolerance_relative = 0.0;
  median.region_bottom_fraction = 1.0;
  EXPECT_NEAR(*boxDepth(depth, box, median), 40.0, 1e-6);
}

TEST(BoxDepth, PersonOffCentreInTheBox) {
  cv::Mat depth(100, 100, CV_32FC1, cv::Scalar(44.0f));
  depth(cv::Rect(30, 20, 3, 25)).setTo(20.3f);  // person at the box's left edge
  const auto d = boxDepth(depth, cv::Rect(30, 20, 12, 30), BoxDepthParams{});
  ASSERT_TRUE(d.has_value());
  EXPECT_NEAR(*d, 20.3, 1e-5);
}

TEST(BoxDepth, NoReturnsAreIgnoredAndAllSkyGivesNothing) {
  cv::Rect box;
  cv::Mat depth = personScene(&box);
  // Sprinkle NaN, +-inf, 0 and AirSim's 65504 over the person.
  for (int r = 50; r < 140; r += 3) {
    depth.at<float>(r, 97) = kNaN;
    depth.at<float>(r, 98) = kInf;
    depth.at<float>(r, 99) = -kInf;
    depth.at<float>(r, 100) = 0.0f;
    depth.at<float>(r, 101) = 65504.0f;
  }
  EXPECT_NEAR(*boxDepth(depth, box, BoxDepthParams{}), 12.0, 0.21);
  const cv::Mat sky(50, 50, CV_32FC1, cv::Scalar(65504.0f));
  EXPECT_FALSE(boxDepth(sky, cv::Rect(10, 10, 20, 20), BoxDepthParams{}).has_value());
  const cv::Mat nan(50, 50, CV_32FC1, cv::Scalar(kNaN));
  EXPECT_FALSE(boxDepth(nan, cv::Rect(10, 10, 20, 20), BoxDepthParams{}).has_value());
}

TEST(BoxDepth, BoxesAreClippedToTheImage) {
  const cv::Mat depth(50, 50, CV_32FC1, cv::Scalar(7.0f));
  EXPECT_NEAR(*boxDepth(depth, cv::Rect(-10, -10, 30, 30), BoxDepthParams{}), 7.0, 1e-6);
  EXPECT_FALSE(boxDepth(depth, cv::Rect(60, 60, 10, 10), BoxDepthParams{}).has_value());
  EXPECT_FALSE(boxDepth(cv::Mat(), cv::Rect(0, 0, 10, 10), BoxDepthParams{}).has_value());
}

TEST(BoxDepth, WrongDepthTypeIsAnError) {
  const cv::Mat millimetres(50, 50, CV_16UC1, cv::Scalar(7000));
  EXPECT_THROW(boxDepth(millimetres, cv::Rect(0, 0, 10, 10), BoxDepthParams{}), PerceptionError);
  const cv::Mat metres = depthFromMillimetres(millimetres);
  EXPECT_NEAR(*boxDepth(metres, cv::Rect(0, 0, 10, 10), BoxDepthParams{}), 7.0, 1e-6);
  cv::Mat with_hole = millimetres.clone();
  with_hole.at<uint16_t>(0, 0) = 0;
  EXPECT_TRUE(std::isnan(depthFromMillimetres(with_hole).at<float>(0, 0)));
  EXPECT_THROW(depthFromMillimetres(metres), PerceptionError);
  BoxDepthParams bad;
  bad.near_percentile = 1.5;
  EXPECT_NE(bad.validate().find("near_percentile"), std::string::npos);
}

LocatedDetection at(double range_m, double bearing_rad, double confidence) {
  LocatedDetection d;
  d.detection.class_name = "person";
  d.detection.confidence = confidence;
  d.bearing_rad = bearing_rad;
  d.range_m = range_m;
  d.depth_m = range_m;
  return d;
}

struct BuilderFixture : ::testing::Test {
  GridGeometry grid;  // 16x16 cells of 15 m
  SensingAction action{grid.index(8, 2), Heading::kNorth};
  MeasurementBuilderParams params;
  CameraPose2D camera = cameraPoseForAction(grid, action);
};

TEST_F(BuilderFixture, RowsAreTheCoreFieldOfViewAndEmptyCellsReadZero) {
  const MeasurementResult r = buildMeasurement(grid, action, camera, {}, params, 3, 17, nullptr);
  const std::vector<FovCell> fov = fieldOfView(grid, action, params.fov);
  ASSERT_EQ(r.measurement.cells.size(), fov.size());
  for (size_t q = 0; q < fov.size(); ++q) {
    EXPECT_EQ(r.measurement.cells[q], fov[q].cell);
    EXPECT_EQ(r.measurement.ranges[q], fov[q].range_cells);
    EXPECT_EQ(r.measurement.y[q], 0.0);
  }
  EXPECT_EQ(r.measurement.agent_id, 3);
  EXPECT_EQ(r.measurement.sequence, 17u);
  EXPECT_TRUE(validateMeasurement(r.measurement, grid, 4).ok());
}

// Every FOV cell's centre, seen at the core's range and bearing, lands in that
// cell: the bearing sign and the heading yaw agree with fieldOfView.
TEST_F(BuilderFixture, DetectionAtEachFovCellCentreLandsInThatCell) {
  for (int h = 0; h < kHeadingCount; ++h) {
    const SensingAction a{grid.index(7, 8), static_cast<Heading>(h)};
    const CameraPose2D pose = cameraPoseForAction(grid, a);
    for (const FovCell& cell : fieldOfView(grid, a, params.fov)) {
      const MeasurementResult r = buildMeasurement(
          grid, a, pose, {at(cell.range_cells * grid.cell_size_m, cell.bearing_rad, 0.8)}, params, 0, 0, nullptr);
      ASSERT_EQ(r.placed.size(), 1u);
      EXPECT_EQ(r.placed[0].cell, cell.cell) << "heading " << h;
      EXPECT_EQ(r.placed[0].placement, Placement::kInView);
      for (size_t q = 0; q < r.measurement.cells.size(); ++q) {
        EXPECT_EQ(r.measurement.y[q], r.measurement.cells[q] == cell.cell ? 0.8 : 0.0);
      }
    }
  }
}

TEST_F(BuilderFixture, LeftBearingLooksWestWhenFacingNorth) {
  // 2 cells ahead and 1 to the left (west) of (8, 2) is (7, 4).
  const double bearing = std::atan2(1.0, 2.0);
  const MeasurementResult r = buildMeasurement(grid, action, camera, {at(std::sqrt(5.0) * 15.0, bearing, 0.6)},
                                               params, 0, 0, nullptr);
  EXPECT_EQ(r.placed[0].cell, grid.index(7, 4));
}

TEST_F(BuilderFixture, StrongestDetectionOfACellWinsAndMissesAreReported) {
  const std::vector<LocatedDetection> detections = {
      at(30.0, 0.0, 0.4), at(31.0, 0.01, 0.9),  // both in (8, 4)
      at(200.0, 0.0, 0.7),                       // beyond the 5-cell FOV, still on the grid
      at(30.0, M_PI / 2, 0.5),                   // to the side: outside the FOV
      at(30.0, M_PI, 0.5),                       // behind: (8, 0), outside the FOV
  };
  LocatedDetection no_depth = at(0.0, 0.0, 0.9);
  no_depth.range_m.reset();
  std::vector<LocatedDetection> all = detections;
  all.push_back(no_depth);
  all.push_back(at(900.0, 0.0, 0.5));  // off the grid
  const MeasurementResult r = buildMeasurement(grid, action, camera, all, params, 0, 0, nullptr);
  const auto row = std::find(r.measurement.cells.begin(), r.measurement.cells.end(), grid.index(8, 4));
  ASSERT_NE(row, r.measurement.cells.end());
  EXPECT_EQ(r.measurement.y[static_cast<size_t>(row - r.measurement.cells.begin())], 0.9);
  double total = 0.0;
  for (double y : r.measurement.y) total += y;
  EXPECT_DOUBLE_EQ(total, 0.9);
  EXPECT_EQ(r.placed[2].placement, Placement::kOutsideFov);
  EXPECT_EQ(r.placed[3].placement, Placement::kOutsideFov);
  EXPECT_EQ(r.placed[4].placement, Placement::kOutsideFov);
  EXPECT_EQ(r.placed[5].placement, Placement::kNoRange);
  EXPECT_EQ(r.placed[6].placement, Placement::kOffGrid);
  EXPECT_TRUE(validateMeasurement(r.measurement, grid, 1).ok());
}

// Paper eq. 2: perceived range = range + N(0, r_u^2), r_u in cells.
TEST_F(BuilderFixture, RangeNoiseHasTheConfiguredSpread) {
  params.add_range_noise = true;
  params.range_noise.radial_sigma_cells = 0.5;
  EXPECT_THROW(buildMeasurement(grid, action, camera, {at(45.0, 0.0, 0.9)}, params, 0, 0, nullptr),
               PerceptionError);
  Rng rng(42);
  const int n = 4000;
  double sum = 0.0, sum_sq = 0.0;
  for (int i = 0; i < n; ++i) {
    const MeasurementResult r = buildMeasurement(grid, action, camera, {at(45.0, 0.0, 0.9)}, params, 0, 0, &rng);
    const double e = *r.placed[0].perceived_range_m - 45.0;
    sum += e;
    sum_sq += e * e;
  }
  const double mean = sum / n, sd = std::sqrt(sum_sq / n - mean * mean);
  // sigma = 7.5 m: the mean's standard error is 0.12 m.
  EXPECT_NEAR(mean, 0.0, 0.5);
  EXPECT_NEAR(sd, 7.5, 0.35);
  // Without noise the range passes through unchanged.
  params.add_range_noise = false;
  const MeasurementResult exact = buildMeasurement(grid, action, camera, {at(45.0, 0.0, 0.9)}, params, 0, 0, nullptr);
  EXPECT_EQ(*exact.placed[0].perceived_range_m, 45.0);
}

TEST_F(BuilderFixture, ActionForPoseIsTheCellAndTheNearestHeading) {
  CameraPose2D pose;
  pose.position_m = {127.0, 38.0};  // in (8, 2)
  const struct {
    double yaw;
    Heading heading;
  } cases[] = {{0.1, Heading::kEast}, {1.2, Heading::kNorth}, {3.0, Heading::kWest}, {-3.0, Heading::kWest},
               {-1.5, Heading::kSouth}, {2 * M_PI + 0.2, Heading::kEast}};
  for (const auto& c : cases) {
    pose.yaw_rad = c.yaw;
    const auto action = actionForPose(grid, pose);
    ASSERT_TRUE(action.has_value());
    EXPECT_EQ(action->cell, grid.index(8, 2));
    EXPECT_EQ(action->heading, c.heading) << "yaw " << c.yaw;
  }
  // The pose of an action gives back that action.
  EXPECT_EQ(*actionForPose(grid, camera), action);
  pose.position_m = {-1.0, 10.0};
  EXPECT_FALSE(actionForPose(grid, pose).has_value());
  pose.position_m = {10.0, std::numeric_limits<double>::quiet_NaN()};
  EXPECT_FALSE(actionForPose(grid, pose).has_value());
}

TEST_F(BuilderFixture, InvalidInputsAreErrors) {
  SensingAction off_grid{grid.cellCount(), Heading::kNorth};
  EXPECT_THROW(buildMeasurement(grid, off_grid, camera, {}, params, 0, 0, nullptr), PerceptionError);
  CameraPose2D bad = camera;
  bad.yaw_rad = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(buildMeasurement(grid, action, bad, {}, params, 0, 0, nullptr), PerceptionError);
  params.fov.max_range_cells = -1.0;
  EXPECT_THROW(buildMeasurement(grid, action, camera, {}, params, 0, 0, nullptr), PerceptionError);
}

}  // namespace
}  // namespace unik::perception
