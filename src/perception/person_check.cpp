#include "unik_search/perception/person_check.hpp"

#include <cmath>

namespace unik::perception {

std::string PersonCheckParams::validate() const {
  if (!(min_height_m >= 0.0 && max_height_m > min_height_m && std::isfinite(max_height_m))) {
    return "person check: need 0 <= min_height_m < max_height_m (finite), got " + std::to_string(min_height_m) +
           " and " + std::to_string(max_height_m) + " m";
  }
  if (!(min_top_height_m >= 0.0 && min_top_height_m < 100.0)) {
    return "person check: min_top_height_m must be in [0, 100) m, got " + std::to_string(min_top_height_m);
  }
  if (!(max_ground_gap_m > 0.0)) {
    return "person check: max_ground_gap_m must be > 0 (inf: no ground test), got " +
           std::to_string(max_ground_gap_m) + " m";
  }
  return {};
}

PersonShape measurePersonShape(const LocatedDetection& located, const CameraIntrinsics& k, DepthKind depth_kind,
                               const CameraMount& mount) {
  PersonShape shape;
  if (!located.depth_m || !(*located.depth_m > 0.0)) return shape;
  const cv::Rect& box = located.detection.box;
  // The depth statistic belongs to the box's centre pixel; planar z there.
  const double xn = (box.x + 0.5 * (box.width - 1) - k.cx) / k.fx;
  const double yn = (box.y + 0.5 * (box.height - 1) - k.cy) / k.fy;
  const double z = depth_kind == DepthKind::kPlanar ? *located.depth_m
                                                    : *located.depth_m / std::sqrt(1.0 + xn * xn + yn * yn);
  // Camera frame y down, axis pitched down by p: forward = z cos p - y sin p.
  const double forward = z * std::cos(mount.pitch_rad) - yn * z * std::sin(mount.pitch_rad);
  if (!(forward > 0.0)) return shape;
  // A row's ray meets the vertical plane `forward` ahead this far below the
  // optical centre (the row does not depend on the lateral offset).
  auto drop = [&](double row) {
    const double below = std::atan((row - k.cy) / k.fy) + mount.pitch_rad;  // [rad] below the horizontal
    return std::abs(below) < 0.5 * M_PI ? forward * std::tan(below) : NAN;
  };
  const double top = drop(box.y - 0.5), bottom = drop(box.y + box.height - 0.5);
  if (!std::isfinite(top) || !std::isfinite(bottom)) return shape;
  shape.forward_m = forward;
  shape.height_m = bottom - top;
  shape.bottom_height_m = mount.height_m - bottom;
  return shape;
}

const char* toString(PersonVerdict verdict) {
  switch (verdict) {
    case PersonVerdict::kPerson: return "person";
    case PersonVerdict::kTooShort: return "too_short";
    case PersonVerdict::kTooTall: return "too_tall";
    case PersonVerdict::kTooLow: return "too_low";
    case PersonVerdict::kOffGround: return "off_ground";
  }
  return "invalid";
}

PersonVerdict judgePersonShape(const PersonShape& shape, const PersonCheckParams& params, double ground_relief_m) {
  if (shape.height_m && *shape.height_m < params.min_height_m) return PersonVerdict::kTooShort;
  if (shape.height_m && *shape.height_m > params.max_height_m) return PersonVerdict::kTooTall;
  if (shape.height_m && *shape.bottom_height_m + *shape.height_m < params.min_top_height_m - ground_relief_m) {
    return PersonVerdict::kTooLow;
  }
  if (shape.bottom_height_m && std::abs(*shape.bottom_height_m) > params.max_ground_gap_m + ground_relief_m) {
    return PersonVerdict::kOffGround;
  }
  return PersonVerdict::kPerson;
}

}  // namespace unik::perception
