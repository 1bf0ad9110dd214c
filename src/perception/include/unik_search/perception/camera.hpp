#pragma once
// Pinhole camera geometry: pixel column -> bearing, depth pixel -> range on
// the ground plane.
#include <string>

namespace unik::perception {

// What a depth image's value means.
enum class DepthKind {
  kPlanar,     // distance along the optical axis (REP 118, AirSim DepthPlanar)
  kEuclidean,  // distance from the optical centre (AirSim DepthPerspective)
};
bool parseDepthKind(const std::string& text, DepthKind* kind);
const char* toString(DepthKind kind);

// Intrinsics in OpenCV's pixel convention (pixel centres at integer
// coordinates, so a symmetric camera has cx = (width - 1) / 2).
struct CameraIntrinsics {
  int width = 0;    // [px]
  int height = 0;   // [px]
  double fx = 0.0;  // [px]
  double fy = 0.0;  // [px]
  double cx = 0.0;  // [px]
  double cy = 0.0;  // [px]

  // A symmetric camera with square pixels and the given horizontal field of
  // view [deg]; AirSim's default camera has 90 deg.
  static CameraIntrinsics fromHorizontalFov(int width, int height, double hfov_deg);
  // Empty when usable, else a message naming the bad field.
  std::string validate() const;

  // Horizontal angle of a pixel column from the optical axis [rad], CCW
  // positive (left of the image centre is positive), as FovCell::bearing_rad.
  double bearingRad(double u) const;
  // Distance in the horizontal plane from the camera to the point seen at
  // pixel (u, v) with depth value `depth` [m]: for planar depth
  // z * sqrt(1 + ((u - cx) / fx)^2); for Euclidean depth the vertical
  // component is removed first.
  double groundRange(double u, double v, double depth, DepthKind kind) const;
};

}  // namespace unik::perception
