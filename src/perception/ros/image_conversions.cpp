#include "unik_search/perception/ros/image_conversions.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include <opencv2/imgproc.hpp>
#include <sensor_msgs/image_encodings.h>

#include "unik_search/perception/depth.hpp"

namespace unik::node {

namespace enc = sensor_msgs::image_encodings;
using unik::perception::CameraIntrinsics;
using unik::perception::CameraPose2D;

namespace {

bool hostIsBigEndian() {
  const uint16_t probe = 1;
  uint8_t first = 0;
  std::memcpy(&first, &probe, 1);
  return first == 0;
}

std::string sizeText(uint32_t width, uint32_t height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

// Checks size, step and data of an image of `bytes_per_pixel`; on success
// *view wraps the message's data (rows `step` apart) as `cv_type`.
FrameError wrap(const sensor_msgs::Image& msg, int bytes_per_pixel, int cv_type, cv::Mat* view,
                std::string* detail) {
  if (msg.width == 0 || msg.height == 0 || msg.data.empty()) {
    *detail = "image is " + sizeText(msg.width, msg.height) + " with " + std::to_string(msg.data.size()) +
              " bytes of data";
    return FrameError::kEmptyImage;
  }
  if (msg.width > 65536 || msg.height > 65536) {
    *detail = "image of " + sizeText(msg.width, msg.height) + " px is implausibly large";
    return FrameError::kBadLayout;
  }
  const uint64_t row_bytes = static_cast<uint64_t>(msg.width) * static_cast<uint64_t>(bytes_per_pixel);
  if (msg.step < row_bytes) {
    *detail = "step " + std::to_string(msg.step) + " is less than width " + std::to_string(msg.width) + " x " +
              std::to_string(bytes_per_pixel) + " bytes of " + msg.encoding;
    return FrameError::kBadLayout;
  }
  const uint64_t needed = static_cast<uint64_t>(msg.step) * (msg.height - 1) + row_bytes;
  if (msg.data.size() < needed) {
    *detail = "data holds " + std::to_string(msg.data.size()) + " bytes but " + sizeText(msg.width, msg.height) +
              " " + msg.encoding + " with step " + std::to_string(msg.step) + " needs " + std::to_string(needed);
    return FrameError::kBadLayout;
  }
  *view = cv::Mat(static_cast<int>(msg.height), static_cast<int>(msg.width), cv_type,
                  const_cast<uint8_t*>(msg.data.data()), msg.step);
  return FrameError::kNone;
}

// Byte-swaps each element of a 2- or 4-byte single-channel image in place.
void swapBytes(cv::Mat* image) {
  const size_t size = image->elemSize();
  for (int r = 0; r < image->rows; ++r) {
    uint8_t* p = image->ptr<uint8_t>(r);
    for (int c = 0; c < image->cols; ++c, p += size) std::reverse(p, p + size);
  }
}

struct Quaternion {
  double x, y, z, w;
};

Quaternion multiply(const Quaternion& a, const Quaternion& b) {
  return {a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y, a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
          a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w, a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z};
}

}  // namespace

const char* toString(FrameError error) {
  switch (error) {
    case FrameError::kNone: return "none";
    case FrameError::kEmptyImage: return "empty_image";
    case FrameError::kBadEncoding: return "bad_encoding";
    case FrameError::kBadLayout: return "bad_layout";
    case FrameError::kSizeMismatch: return "size_mismatch";
    case FrameError::kBadCameraInfo: return "bad_camera_info";
    case FrameError::kStale: return "stale_frame";
    case FrameError::kNoTransform: return "no_transform";
    case FrameError::kBadCameraPose: return "bad_camera_pose";
    case FrameError::kOffGrid: return "camera_off_grid";
    case FrameError::kPipeline: return "pipeline_error";
  }
  return "invalid";
}

FrameError colorFromMessage(const sensor_msgs::Image& msg, cv::Mat* image, std::string* detail) {
  int type = 0;
  int code = -1;  // cv::cvtColor code to BGR order, -1: none
  if (msg.encoding == enc::BGR8 || msg.encoding == enc::TYPE_8UC3) {
    type = CV_8UC3;
  } else if (msg.encoding == enc::RGB8) {
    type = CV_8UC3;
    code = cv::COLOR_RGB2BGR;
  } else if (msg.encoding == enc::BGRA8 || msg.encoding == enc::TYPE_8UC4) {
    type = CV_8UC4;
  } else if (msg.encoding == enc::RGBA8) {
    type = CV_8UC4;
    code = cv::COLOR_RGBA2BGRA;
  } else if (msg.encoding == enc::MONO8 || msg.encoding == enc::TYPE_8UC1) {
    type = CV_8UC1;
  } else {
    *detail = "colour image encoding '" + msg.encoding +
              "' is not read (bgr8, rgb8, bgra8, rgba8 or mono8; use image_proc for Bayer or YUV)";
    return FrameError::kBadEncoding;
  }
  cv::Mat view;
  const FrameError error = wrap(msg, CV_ELEM_SIZE(type), type, &view, detail);
  if (error != FrameError::kNone) return error;
  if (code >= 0) {
    cv::cvtColor(view, *image, code);
  } else {
    *image = view.clone();
  }
  return FrameError::kNone;
}

FrameError depthFromMessage(const sensor_msgs::Image& msg, cv::Mat* depth_m, std::string* detail) {
  const bool metres = msg.encoding == enc::TYPE_32FC1;
  const bool millimetres = msg.encoding == enc::TYPE_16UC1;
  if (!metres && !millimetres) {
    *detail = "depth image encoding '" + msg.encoding + "' is not read (32FC1 in metres or 16UC1 in millimetres)";
    return FrameError::kBadEncoding;
  }
  cv::Mat view;
  const FrameError error = wrap(msg, metres ? 4 : 2, metres ? CV_32FC1 : CV_16UC1, &view, detail);
  if (error != FrameError::kNone) return error;
  cv::Mat copy = view.clone();
  if ((msg.is_bigendian != 0) != hostIsBigEndian()) swapBytes(&copy);
  *depth_m = metres ? copy : unik::perception::depthFromMillimetres(copy);
  return FrameError::kNone;
}

FrameError intrinsicsFromMessage(const sensor_msgs::CameraInfo& msg, CameraIntrinsics* k, std::string* detail) {
  if (msg.binning_x > 1 || msg.binning_y > 1) {
    *detail = "camera info has binning " + std::to_string(msg.binning_x) + "x" + std::to_string(msg.binning_y) +
              " (not supported: publish the binned image's own K)";
    return FrameError::kBadCameraInfo;
  }
  const bool full_roi = (msg.roi.width == 0 && msg.roi.height == 0) ||
                        (msg.roi.x_offset == 0 && msg.roi.y_offset == 0 && msg.roi.width == msg.width &&
                         msg.roi.height == msg.height);
  if (!full_roi) {
    *detail = "camera info has a region of interest " + sizeText(msg.roi.width, msg.roi.height) + " at (" +
              std::to_string(msg.roi.x_offset) + ", " + std::to_string(msg.roi.y_offset) + ") (not supported)";
    return FrameError::kBadCameraInfo;
  }
  CameraIntrinsics out;
  out.width = static_cast<int>(std::min<uint32_t>(msg.width, 1u << 30));
  out.height = static_cast<int>(std::min<uint32_t>(msg.height, 1u << 30));
  out.fx = msg.K[0];
  out.cx = msg.K[2];
  out.fy = msg.K[4];
  out.cy = msg.K[5];
  if (const std::string e = out.validate(); !e.empty()) {
    *detail = "camera info: " + e;
    return FrameError::kBadCameraInfo;
  }
  *k = out;
  return FrameError::kNone;
}

FrameError cameraPoseFromTransform(const geometry_msgs::Transform& t, CameraPose2D* pose, std::string* detail) {
  const geometry_msgs::Quaternion& q = t.rotation;
  const double norm = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  if (!std::isfinite(t.translation.x) || !std::isfinite(t.translation.y) || !std::isfinite(norm) || norm < 1e-9) {
    *detail = "the map -> camera transform is not finite or its rotation is zero";
    return FrameError::kBadCameraPose;
  }
  const double x = q.x / norm, y = q.y / norm, z = q.z / norm, w = q.w / norm;
  // The optical axis (the frame's z) in the map: R's third column.
  const double ax = 2.0 * (x * z + w * y);
  const double ay = 2.0 * (y * z - w * x);
  const double az = 1.0 - 2.0 * (x * x + y * y);
  if (std::hypot(ax, ay) < std::sin(10.0 * M_PI / 180.0)) {
    *detail = "the camera's optical axis points " + std::string(az > 0 ? "up" : "down") +
              " (is the image's frame_id an optical frame, z forward?)";
    return FrameError::kBadCameraPose;
  }
  pose->position_m = Eigen::Vector2d(t.translation.x, t.translation.y);
  pose->yaw_rad = std::atan2(ay, ax);
  return FrameError::kNone;
}

unik::perception::CameraMount cameraMountFromTransform(const geometry_msgs::Transform& t) {
  const geometry_msgs::Quaternion& q = t.rotation;
  const double norm = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  const double x = q.x / norm, y = q.y / norm;
  // The optical axis' vertical component in the map: R's third column, z.
  const double az = 1.0 - 2.0 * (x * x + y * y);
  return {t.translation.z, -std::asin(std::clamp(az, -1.0, 1.0))};
}

void toColorMessage(const cv::Mat& bgr, sensor_msgs::Image* msg) {
  CV_Assert(bgr.type() == CV_8UC3);
  msg->encoding = enc::BGR8;
  msg->width = static_cast<uint32_t>(bgr.cols);
  msg->height = static_cast<uint32_t>(bgr.rows);
  msg->is_bigendian = hostIsBigEndian() ? 1 : 0;
  msg->step = static_cast<uint32_t>(bgr.cols * 3);
  msg->data.resize(static_cast<size_t>(msg->step) * msg->height);
  for (int r = 0; r < bgr.rows; ++r) {
    std::memcpy(msg->data.data() + static_cast<size_t>(r) * msg->step, bgr.ptr(r), msg->step);
  }
}

void toDepthMessage(const cv::Mat& depth_m, sensor_msgs::Image* msg) {
  CV_Assert(depth_m.type() == CV_32FC1);
  msg->encoding = enc::TYPE_32FC1;
  msg->width = static_cast<uint32_t>(depth_m.cols);
  msg->height = static_cast<uint32_t>(depth_m.rows);
  msg->is_bigendian = hostIsBigEndian() ? 1 : 0;
  msg->step = static_cast<uint32_t>(depth_m.cols * 4);
  msg->data.resize(static_cast<size_t>(msg->step) * msg->height);
  for (int r = 0; r < depth_m.rows; ++r) {
    std::memcpy(msg->data.data() + static_cast<size_t>(r) * msg->step, depth_m.ptr(r), msg->step);
  }
}

void toCameraInfo(const CameraIntrinsics& k, sensor_msgs::CameraInfo* msg) {
  msg->width = static_cast<uint32_t>(k.width);
  msg->height = static_cast<uint32_t>(k.height);
  msg->distortion_model = "plumb_bob";
  msg->D.assign(5, 0.0);
  msg->K = {k.fx, 0.0, k.cx, 0.0, k.fy, k.cy, 0.0, 0.0, 1.0};
  msg->R = {1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0};
  msg->P = {k.fx, 0.0, k.cx, 0.0, 0.0, k.fy, k.cy, 0.0, 0.0, 0.0, 1.0, 0.0};
  msg->binning_x = 0;
  msg->binning_y = 0;
  msg->roi = sensor_msgs::RegionOfInterest();
}

geometry_msgs::Transform opticalTransform(const CameraPose2D& pose, double height_m) {
  const Quaternion yaw{0.0, 0.0, std::sin(0.5 * pose.yaw_rad), std::cos(0.5 * pose.yaw_rad)};
  const Quaternion link_to_optical{-0.5, 0.5, -0.5, 0.5};  // REP 103: z forward, x right, y down
  const Quaternion q = multiply(yaw, link_to_optical);
  geometry_msgs::Transform t;
  t.translation.x = pose.position_m.x();
  t.translation.y = pose.position_m.y();
  t.translation.z = height_m;
  t.rotation.x = q.x;
  t.rotation.y = q.y;
  t.rotation.z = q.z;
  t.rotation.w = q.w;
  return t;
}

}  // namespace unik::node
