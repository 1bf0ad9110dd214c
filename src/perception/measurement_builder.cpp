#include "unik_search/perception/measurement_builder.hpp"

#include <algorithm>
#include <cmath>

#include "unik_search/perception/error.hpp"

namespace unik::perception {

std::vector<LocatedDetection> locateDetections(const std::vector<Detection>& detections,
                                               const cv::Mat& depth_m,
                                               const CameraIntrinsics& intrinsics,
                                               DepthKind depth_kind,
                                               const BoxDepthParams& box_depth) {
  std::vector<LocatedDetection> located;
  located.reserve(detections.size());
  for (const Detection& d : detections) {
    LocatedDetection l;
    l.detection = d;
    // Pixel centres at integer coordinates: a box [x, x + w) has its centre
    // at x + (w - 1) / 2.
    const double u = d.box.x + 0.5 * (d.box.width - 1);
    const double v = d.box.y + 0.5 * (d.box.height - 1);
    l.bearing_rad = intrinsics.bearingRad(u);
    if (!depth_m.empty()) {
      l.depth_m = boxDepth(depth_m, d.box, box_depth);
      if (l.depth_m) l.range_m = intrinsics.groundRange(u, v, *l.depth_m, depth_kind);
    }
    located.push_back(l);
  }
  return located;
}

CameraPose2D cameraPoseForAction(const GridGeometry& grid, const SensingAction& action) {
  CameraPose2D pose;
  pose.position_m = grid.cellCenterMeters(action.cell);
  pose.yaw_rad = headingYaw(action.heading);
  return pose;
}

std::optional<SensingAction> actionForPose(const GridGeometry& grid, const CameraPose2D& camera) {
  if (!camera.position_m.allFinite() || !std::isfinite(camera.yaw_rad)) return std::nullopt;
  const int cell = grid.cellAtMeters(camera.position_m);
  if (cell < 0) return std::nullopt;
  Heading best = Heading::kNorth;
  double best_error = INFINITY;
  for (int h = 0; h < kHeadingCount; ++h) {
    const Heading heading = static_cast<Heading>(h);
    const double error = std::abs(std::remainder(camera.yaw_rad - headingYaw(heading), 2.0 * M_PI));
    if (error < best_error - 1e-12) {
      best_error = error;
      best = heading;
    }
  }
  return SensingAction{cell, best};
}

std::string MeasurementBuilderParams::validate() const {
  std::string error = fov.validate();
  if (error.empty() && add_range_noise) error = range_noise.validate();
  return error;
}

const char* toString(Placement placement) {
  switch (placement) {
    case Placement::kInView: return "in_view";
    case Placement::kNoRange: return "no_range";
    case Placement::kBehind: return "behind_camera";
    case Placement::kOffGrid: return "off_grid";
    case Placement::kOutsideFov: return "outside_fov";
  }
  return "invalid";
}

MeasurementResult buildMeasurement(const GridGeometry& grid, const SensingAction& action,
                                   const CameraPose2D& camera,
                                   const std::vector<LocatedDetection>& detections,
                                   const MeasurementBuilderParams& params, int agent_id,
                                   uint64_t sequence, Rng* rng) {
  if (const std::string e = grid.validate(); !e.empty()) throw PerceptionError("grid: " + e);
  if (const std::string e = params.validate(); !e.empty()) throw PerceptionError("measurement: " + e);
  if (!grid.containsIndex(action.cell) || !headingFromInt(static_cast<int>(action.heading))) {
    throw PerceptionError("action cell " + std::to_string(action.cell) + " is not a cell of the " +
                          std::to_string(grid.width) + "x" + std::to_string(grid.height) + " grid");
  }
  if (!camera.position_m.allFinite() || !std::isfinite(camera.yaw_rad)) {
    throw PerceptionError("camera pose is not finite");
  }
  if (params.add_range_noise && rng == nullptr) {
    throw PerceptionError("add_range_noise needs a random number generator");
  }

  const std::vector<FovCell> fov = fieldOfView(grid, action, params.fov);
  MeasurementResult result;
  Measurement& m = result.measurement;
  m.agent_id = agent_id;
  m.sequence = sequence;
  m.action = action;
  for (const FovCell& row : fov) {
    m.cells.push_back(row.cell);
    m.ranges.push_back(row.range_cells);
    m.y.push_back(0.0);
  }

  for (const LocatedDetection& d : detections) {
    PlacedDetection p;
    p.located = d;
    if (!d.range_m || !std::isfinite(*d.range_m)) {
      p.placement = Placement::kNoRange;
      result.placed.push_back(p);
      continue;
    }
    double range = *d.range_m;
    if (params.add_range_noise) {
      range += params.range_noise.radial_sigma_cells * grid.cell_size_m * rng->normal();
    }
    p.perceived_range_m = range;
    if (range <= 0.0) {
      p.placement = Placement::kBehind;
      result.placed.push_back(p);
      continue;
    }
    const double angle = camera.yaw_rad + d.bearing_rad;
    const Eigen::Vector2d point = camera.position_m + range * Eigen::Vector2d(std::cos(angle), std::sin(angle));
    p.cell = grid.cellAtMeters(point);
    if (p.cell < 0) {
      p.placement = Placement::kOffGrid;
    } else {
      const auto it = std::find(m.cells.begin(), m.cells.end(), p.cell);
      if (it == m.cells.end()) {
        p.placement = Placement::kOutsideFov;
      } else {
        // One target per cell (paper, Remark 2): several boxes in one cell
        // are one observation, as confident as the strongest.
        double& y = m.y[static_cast<size_t>(it - m.cells.begin())];
        y = std::max(y, std::clamp(d.detection.confidence, 0.0, 1.0));
        p.placement = Placement::kInView;
      }
    }
    result.placed.push_back(p);
  }
  return result;
}

}  // namespace unik::perception
