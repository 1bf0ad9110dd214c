#include "unik_search/perception/camera.hpp"

#include <cmath>

namespace unik::perception {

bool parseDepthKind(const std::string& text, DepthKind* kind) {
  if (text == "planar") {
    *kind = DepthKind::kPlanar;
    return true;
  }
  if (text == "euclidean" || text == "perspective") {
    *kind = DepthKind::kEuclidean;
    return true;
  }
  return false;
}

const char* toString(DepthKind kind) { return kind == DepthKind::kPlanar ? "planar" : "euclidean"; }

CameraIntrinsics CameraIntrinsics::fromHorizontalFov(int width, int height, double hfov_deg) {
  CameraIntrinsics k;
  k.width = width;
  k.height = height;
  k.fx = 0.5 * width / std::tan(0.5 * hfov_deg * M_PI / 180.0);
  k.fy = k.fx;
  k.cx = 0.5 * (width - 1);
  k.cy = 0.5 * (height - 1);
  return k;
}

std::string CameraIntrinsics::validate() const {
  if (width < 1 || height < 1) {
    return "camera size must be at least 1x1 px, got " + std::to_string(width) + "x" +
           std::to_string(height);
  }
  if (!(fx > 0.0) || !std::isfinite(fx) || !(fy > 0.0) || !std::isfinite(fy)) {
    return "camera focal lengths fx, fy must be positive, got " + std::to_string(fx) + ", " +
           std::to_string(fy) + " (an all-zero CameraInfo K?)";
  }
  if (!std::isfinite(cx) || !std::isfinite(cy)) return "camera principal point is not finite";
  return {};
}

double CameraIntrinsics::bearingRad(double u) const { return std::atan2(cx - u, fx); }

double CameraIntrinsics::groundRange(double u, double v, double depth, DepthKind kind) const {
  const double xn = (u - cx) / fx;
  if (kind == DepthKind::kPlanar) return depth * std::sqrt(1.0 + xn * xn);
  const double yn = (v - cy) / fy;
  return depth * std::sqrt((1.0 + xn * xn) / (1.0 + xn * xn + yn * yn));
}

}  // namespace unik::perception
