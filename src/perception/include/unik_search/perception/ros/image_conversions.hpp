#pragma once
// Conversions between sensor_msgs and the perception library's types
// (cv::Mat images, CameraIntrinsics, CameraPose2D). Every encoding is
// handled explicitly: what is not listed is refused with a named reason.
#include <string>

#include <geometry_msgs/Transform.h>
#include <opencv2/core.hpp>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>

#include "unik_search/perception/camera.hpp"
#include "unik_search/perception/measurement_builder.hpp"
#include "unik_search/perception/tiling.hpp"

namespace unik::node {

// Why a frame was not turned into a measurement. The names are the
// detector's counters (warnings and diagnostics).
enum class FrameError {
  kNone = 0,
  kEmptyImage,     // no pixels (0 width or height, or no data)
  kBadEncoding,    // an encoding the detector does not read
  kBadLayout,      // step or data size inconsistent with width, height and encoding
  kSizeMismatch,   // colour, depth and camera info of different sizes
  kBadCameraInfo,  // zero focal length, binning or a region of interest
  kStale,          // older than detector/max_frame_age when its turn came
  kNoTransform,    // no map -> camera transform at the image's stamp
  kBadCameraPose,  // the camera looks straight up or down
  kOffGrid,        // the camera is outside the grid
  kPipeline,       // the detection pipeline refused the inputs
};
constexpr int kFrameErrorCount = 11;
const char* toString(FrameError error);

// Colour image as 8-bit BGR, BGRA or grey (a copy; rgb8 and rgba8 are
// swapped to BGR order). Reads bgr8, rgb8, bgra8, rgba8, mono8 (and 8UC3,
// 8UC1, taken as BGR and grey). kNone on success, else the reason and
// *detail says what was wrong.
FrameError colorFromMessage(const sensor_msgs::Image& msg, cv::Mat* image, std::string* detail);

// Depth image as CV_32FC1 [m]: 32FC1 metres as they are, 16UC1 millimetres
// (REP 118) scaled with 0 as NaN (no return). Either byte order.
FrameError depthFromMessage(const sensor_msgs::Image& msg, cv::Mat* depth_m, std::string* detail);

// K of a CameraInfo (the image is taken as rectified: distortion is not
// applied). Refuses zero or non-finite focal lengths, binning and a region
// of interest smaller than the image.
FrameError intrinsicsFromMessage(const sensor_msgs::CameraInfo& msg, unik::perception::CameraIntrinsics* k,
                                 std::string* detail);

// map -> optical frame (REP 103: z forward, x right, y down) as the camera's
// ground position and the yaw of its optical axis. kBadCameraPose when the
// axis is within 10 deg of vertical or the transform is not finite.
FrameError cameraPoseFromTransform(const geometry_msgs::Transform& map_to_optical,
                                   unik::perception::CameraPose2D* pose, std::string* detail);

// The same transform's height above the map's ground plane (z = 0) and the
// optical axis' pitch below the horizontal (down positive): the mount the
// tiled detection's horizon band follows. Call after cameraPoseFromTransform
// accepted the transform.
unik::perception::CameraMount cameraMountFromTransform(const geometry_msgs::Transform& map_to_optical);

// The other way, for the simulated camera: bgr8, 32FC1 [m], and a CameraInfo
// with K, P, R = I and no distortion (plumb_bob, D = 0).
void toColorMessage(const cv::Mat& bgr, sensor_msgs::Image* msg);
void toDepthMessage(const cv::Mat& depth_m, sensor_msgs::Image* msg);
void toCameraInfo(const unik::perception::CameraIntrinsics& k, sensor_msgs::CameraInfo* msg);

// The map -> optical frame transform of a camera at `position_m`, `height_m`
// above the ground, looking horizontally along `yaw_rad` (inverse of
// cameraPoseFromTransform; for tests and the simulated camera).
geometry_msgs::Transform opticalTransform(const unik::perception::CameraPose2D& pose, double height_m);

}  // namespace unik::node
