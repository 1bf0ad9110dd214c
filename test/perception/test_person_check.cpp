// The person check: a box's metric height and ground contact from its depth
// (synthetic boxes on synthetic depth images with analytic answers).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "unik_search/perception/cli_options.hpp"
#include "unik_search/perception/person_check.hpp"
#include "unik_search/perception/pipeline.hpp"

namespace unik::perception {
namespace {

const double kDeg = M_PI / 180.0;

CameraIntrinsics camera1280() { return CameraIntrinsics::fromHorizontalFov(1280, 720, 90.0); }  // f 640, cy 359.5

Detection box(int x, int y, int w, int h) {
  Detection d;
  d.class_name = "person";
  d.confidence = 0.5;
  d.box = cv::Rect(x, y, w, h);
  return d;
}

// Sky (no return) everywhere but `object`, which is at planar depth `z_m`.
cv::Mat depthWithObject(const cv::Rect& object, float z_m) {
  cv::Mat depth(720, 1280, CV_32FC1, cv::Scalar(std::numeric_limits<float>::infinity()));
  depth(object).setTo(z_m);
  return depth;
}

PersonShape shapeOnDepth(const Detection& d, const cv::Mat& depth, const CameraMount& mount) {
  const CameraIntrinsics k = camera1280();
  const std::vector<LocatedDetection> located = locateDetections({d}, depth, k, DepthKind::kPlanar, BoxDepthParams{});
  return measurePersonShape(located.at(0), k, DepthKind::kPlanar, mount);
}

TEST(PersonCheck, PersonAt64MetresPassesAndTheSamePixelBoxAt15MetresIsRefused) {
  // Level camera 1.8 m up: feet 64 m ahead on row 359.5 + 640 * 1.8 / 64 =
  // 377.5, the bottom edge of a box over rows 358-377; 20 px are 2.0 m there.
  const Detection d = box(600, 358, 8, 20);
  const CameraMount mount{1.8, 0.0};
  const PersonShape far = shapeOnDepth(d, depthWithObject(d.box, 64.0f), mount);
  ASSERT_TRUE(far.height_m && far.bottom_height_m && far.forward_m);
  EXPECT_NEAR(*far.forward_m, 64.0, 1e-9);
  EXPECT_NEAR(*far.height_m, 20.0 * 64.0 / 640.0, 1e-9);
  EXPECT_NEAR(*far.bottom_height_m, 0.0, 1e-9);
  EXPECT_EQ(judgePersonShape(far, PersonCheckParams{}), PersonVerdict::kPerson);

  // A box of the same pixel size on the ground 15 m ahead (bottom edge on
  // the feet row 359.5 + 640 * 1.8 / 15 = 436.3): a 0.47 m object whose top
  // is no person's head height, a rock or a bush.
  const Detection rock = box(600, 417, 8, 20);
  const PersonShape low = shapeOnDepth(rock, depthWithObject(rock.box, 15.0f), mount);
  ASSERT_TRUE(low.height_m && low.bottom_height_m);
  EXPECT_NEAR(*low.height_m, 20.0 * 15.0 / 640.0, 1e-9);
  EXPECT_NEAR(*low.bottom_height_m, 1.8 - 15.0 * 77.0 / 640.0, 1e-9);
  EXPECT_EQ(judgePersonShape(low, PersonCheckParams{}), PersonVerdict::kTooLow);

  // The first box's rows at 15 m: 0.47 m tall, from 1.38 to 1.85 m above the
  // ground, the head and shoulders of a person hidden below them: kept by
  // default, too short for a whole person's box.
  const PersonShape head = shapeOnDepth(d, depthWithObject(d.box, 15.0f), mount);
  ASSERT_TRUE(head.height_m && head.bottom_height_m);
  EXPECT_NEAR(*head.bottom_height_m, 1.8 - 15.0 * 18.0 / 640.0, 1e-9);
  EXPECT_EQ(judgePersonShape(head, PersonCheckParams{}), PersonVerdict::kPerson);
  PersonCheckParams whole;
  whole.min_height_m = 1.0;
  EXPECT_EQ(judgePersonShape(head, whole), PersonVerdict::kTooShort);

  // ... and at 120 m: 3.75 m tall, a trunk rather than a person.
  const PersonShape deep = shapeOnDepth(d, depthWithObject(d.box, 120.0f), mount);
  ASSERT_TRUE(deep.height_m);
  EXPECT_NEAR(*deep.height_m, 3.75, 1e-9);
  EXPECT_EQ(judgePersonShape(deep, PersonCheckParams{}), PersonVerdict::kTooTall);
}

TEST(PersonCheck, ThePersonsDepthIsTheNearSurfaceNotTheBackground) {
  // A 1.75 m person 32 m ahead (edges on rows 360.5 and 395.5: 35 px) in a
  // box twice its width over grass 50-60 m away: the box depth is the person's.
  const CameraMount mount{1.8, 0.0};
  const Detection d = box(600, 361, 20, 35);
  cv::Mat depth = depthWithObject(cv::Rect(0, 360, 1280, 360), 60.0f);
  depth(d.box).setTo(50.0f);
  depth(cv::Rect(605, 361, 10, 35)).setTo(32.0f);
  const PersonShape shape = shapeOnDepth(d, depth, mount);
  ASSERT_TRUE(shape.height_m && shape.bottom_height_m);
  EXPECT_NEAR(*shape.height_m, 1.75, 1e-9);
  EXPECT_NEAR(*shape.bottom_height_m, 0.0, 1e-9);
}

TEST(PersonCheck, LimitsAreInclusiveAndTheGroundGapIsTwoSided) {
  PersonCheckParams p;  // heights [1.0, 2.6] m, top at least 0.75 m up, 1.5 m off the ground
  p.min_height_m = 1.0;
  p.min_top_height_m = 0.75;
  auto shape = [](double height, double bottom) {
    PersonShape s;
    s.forward_m = 30.0;
    s.height_m = height;
    s.bottom_height_m = bottom;
    return s;
  };
  EXPECT_EQ(judgePersonShape(shape(1.0, 0.0), p), PersonVerdict::kPerson);
  EXPECT_EQ(judgePersonShape(shape(2.6, 0.0), p), PersonVerdict::kPerson);
  EXPECT_EQ(judgePersonShape(shape(std::nextafter(1.0, 0.0), 0.0), p), PersonVerdict::kTooShort);
  EXPECT_EQ(judgePersonShape(shape(std::nextafter(2.6, 3.0), 0.0), p), PersonVerdict::kTooTall);
  // The top: 1.0 - 0.25 = 0.75 m is enough, a hair lower is not.
  EXPECT_EQ(judgePersonShape(shape(1.0, -0.25), p), PersonVerdict::kPerson);
  PersonCheckParams any_height = p;
  any_height.min_height_m = 0.0;
  EXPECT_EQ(judgePersonShape(shape(std::nextafter(1.0, 0.0), -0.25), any_height), PersonVerdict::kTooLow);
  EXPECT_EQ(judgePersonShape(shape(1.7, 1.5), p), PersonVerdict::kPerson);
  EXPECT_EQ(judgePersonShape(shape(2.5, -1.5), p), PersonVerdict::kPerson);
  EXPECT_EQ(judgePersonShape(shape(1.7, 1.51), p), PersonVerdict::kOffGround);
  EXPECT_EQ(judgePersonShape(shape(2.5, -1.51), p), PersonVerdict::kOffGround);
  // No depth: nothing to judge by, kept (it cannot be placed anyway).
  EXPECT_EQ(judgePersonShape(PersonShape{}, p), PersonVerdict::kPerson);
}

TEST(PersonCheck, GroundReliefLowersTheTopLimitAndWidensTheGroundGap) {
  // On ground up to 0.5 m below the camera's plane a person whose torso box
  // tops out 0.6 m above that plane is kept; on the flat it is too low.
  PersonCheckParams p;  // top at least 0.8 m up, bottom within 1.5 m of the ground
  PersonShape torso;
  torso.forward_m = 45.0;
  torso.height_m = 0.9;
  torso.bottom_height_m = -0.3;
  EXPECT_EQ(judgePersonShape(torso, p), PersonVerdict::kTooLow);
  EXPECT_EQ(judgePersonShape(torso, p, 0.5), PersonVerdict::kPerson);
  EXPECT_EQ(judgePersonShape(torso, p, 0.2), PersonVerdict::kPerson);  // 0.6 >= 0.8 - 0.2 exactly
  EXPECT_EQ(judgePersonShape(torso, p, 0.19), PersonVerdict::kTooLow);
  PersonShape raised = torso;
  raised.height_m = 1.7;
  raised.bottom_height_m = 1.8;  // 1.8 m up: off the flat ground, on ground 0.5 m higher within the gap
  EXPECT_EQ(judgePersonShape(raised, p), PersonVerdict::kOffGround);
  EXPECT_EQ(judgePersonShape(raised, p, 0.5), PersonVerdict::kPerson);
}

TEST(PersonCheck, PersonOnACrownFloats) {
  // A person-sized box (1.75 m at 50 m) whose bottom is 3 m above the ground.
  const CameraMount mount{1.8, 0.0};
  const double feet_row = 359.5 + 640.0 * (1.8 - 3.0) / 50.0;  // 344.1
  const int bottom = static_cast<int>(std::lround(feet_row + 0.5));
  const Detection d = box(300, bottom - 22, 9, 22);
  const PersonShape shape = shapeOnDepth(d, depthWithObject(d.box, 50.0f), mount);
  ASSERT_TRUE(shape.height_m && shape.bottom_height_m);
  EXPECT_NEAR(*shape.height_m, 22.0 * 50.0 / 640.0, 1e-9);
  EXPECT_NEAR(*shape.bottom_height_m, 3.0, 50.0 / 640.0);
  EXPECT_EQ(judgePersonShape(shape, PersonCheckParams{}), PersonVerdict::kOffGround);
}

TEST(PersonCheck, PitchedCameraAgreesWithTheGroundRows) {
  // A 1.75 m person `forward` ahead of a camera 2.5 m up pitched down 8 deg,
  // its box from groundRow (rounded to whole pixels): height and ground
  // contact within a row and a half's worth of metres.
  const CameraIntrinsics k = camera1280();
  const CameraMount mount{2.5, 8.0 * kDeg};
  for (const double forward : {12.0, 30.0, 60.0}) {
    const double feet = groundRow(k, mount, forward, 0.0), head = groundRow(k, mount, forward, 1.75);
    const int top = static_cast<int>(std::lround(head + 0.5)), bottom = static_cast<int>(std::lround(feet + 0.5));
    LocatedDetection l;
    l.detection = box(200, top, 10, bottom - top);
    // Planar depth of the box's centre on the person: z = f cos p + drop sin p.
    const double centre_row = top + 0.5 * (bottom - top - 1);
    const double below = std::atan((centre_row - k.cy) / k.fy) + mount.pitch_rad;
    const double drop = forward * std::tan(below);
    l.depth_m = forward * std::cos(mount.pitch_rad) + drop * std::sin(mount.pitch_rad);
    const PersonShape planar = measurePersonShape(l, k, DepthKind::kPlanar, mount);
    ASSERT_TRUE(planar.height_m && planar.bottom_height_m && planar.forward_m);
    const double px_m = 1.5 * forward / k.fy;  // [m] a row and a half's worth (rounded rows, slant)
    EXPECT_NEAR(*planar.forward_m, forward, 1e-9);
    EXPECT_NEAR(*planar.height_m, 1.75, px_m) << forward << " m";
    EXPECT_NEAR(*planar.bottom_height_m, 0.0, px_m) << forward << " m";
    // The same point as a Euclidean depth gives the same shape.
    const double xn = (l.detection.box.x + 0.5 * (l.detection.box.width - 1) - k.cx) / k.fx;
    const double yn = (centre_row - k.cy) / k.fy;
    LocatedDetection e = l;
    e.depth_m = *l.depth_m * std::sqrt(1.0 + xn * xn + yn * yn);
    const PersonShape euclidean = measurePersonShape(e, k, DepthKind::kEuclidean, mount);
    ASSERT_TRUE(euclidean.height_m && euclidean.bottom_height_m);
    EXPECT_NEAR(*euclidean.height_m, *planar.height_m, 1e-9);
    EXPECT_NEAR(*euclidean.bottom_height_m, *planar.bottom_height_m, 1e-9);
  }
}

TEST(PersonCheck, NoDepthGivesNoShape) {
  const cv::Mat sky(720, 1280, CV_32FC1, cv::Scalar(std::numeric_limits<float>::infinity()));
  const PersonShape shape = shapeOnDepth(box(600, 300, 8, 20), sky, CameraMount{});
  EXPECT_FALSE(shape.height_m || shape.bottom_height_m || shape.forward_m);
  EXPECT_EQ(judgePersonShape(shape, PersonCheckParams{}), PersonVerdict::kPerson);
}

TEST(PersonCheck, ParametersAreValidatedByName) {
  EXPECT_EQ(PersonCheckParams{}.validate(), "");
  PersonCheckParams p;
  p.min_height_m = 2.0;
  p.max_height_m = 1.5;
  EXPECT_NE(p.validate().find("min_height_m"), std::string::npos) << p.validate();
  p = PersonCheckParams{};
  p.max_height_m = std::numeric_limits<double>::infinity();
  EXPECT_NE(p.validate().find("max_height_m"), std::string::npos) << p.validate();
  p = PersonCheckParams{};
  p.min_top_height_m = -0.1;
  EXPECT_NE(p.validate().find("min_top_height_m"), std::string::npos) << p.validate();
  p = PersonCheckParams{};
  p.max_ground_gap_m = 0.0;
  EXPECT_NE(p.validate().find("max_ground_gap_m"), std::string::npos) << p.validate();
  p.max_ground_gap_m = std::numeric_limits<double>::infinity();  // no ground test
  EXPECT_EQ(p.validate(), "");
  PipelineParams pipeline;
  pipeline.person_check.min_height_m = -1.0;
  EXPECT_NE(pipeline.validate().find("person check"), std::string::npos) << pipeline.validate();
}

TEST(PersonCheck, CommandLineOptionIsOnOrOff) {
  PersonCheckParams p;
  EXPECT_EQ(parsePersonCheckOption("on", &p), "");
  EXPECT_TRUE(p.enabled);
  EXPECT_EQ(parsePersonCheckOption("off", &p), "");
  EXPECT_FALSE(p.enabled);
  EXPECT_NE(parsePersonCheckOption("yes", &p).find("--person-check"), std::string::npos);
  EXPECT_FALSE(p.enabled);
}

}  // namespace
}  // namespace unik::perception
