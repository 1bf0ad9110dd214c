#pragma once
// From detections in an RGB-D frame to the action's Measurement: each
// detection gets a bearing and a range, lands in a grid cell, and every cell
// of the action's field of view gets the detector's confidence of a target
// there (0 for cells seen and empty).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "unik_search/core/action.hpp"
#include "unik_search/core/grid.hpp"
#include "unik_search/core/measurement.hpp"
#include "unik_search/core/noise.hpp"
#include "unik_search/core/rng.hpp"
#include "unik_search/perception/camera.hpp"
#include "unik_search/perception/depth.hpp"
#include "unik_search/perception/detector.hpp"

namespace unik::perception {

struct LocatedDetection {
  Detection detection;
  double bearing_rad = 0.0;        // [rad] from the optical axis, CCW positive
  std::optional<double> depth_m;   // [m] box depth statistic (the depth image's value)
  std::optional<double> range_m;   // [m] camera-to-object distance in the ground plane
};

// Bearing from the box's centre column; depth and range from the depth image
// (CV_32FC1 [m], same size as the detector's image) when it is not empty.
std::vector<LocatedDetection> locateDetections(const std::vector<Detection>& detections,
                                               const cv::Mat& depth_m,
                                               const CameraIntrinsics& intrinsics,
                                               DepthKind depth_kind,
                                               const BoxDepthParams& box_depth);

// Camera position and optical-axis yaw in the map frame.
struct CameraPose2D {
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();  // [m]
  double yaw_rad = 0.0;  // [rad] REP 103: 0 = east, CCW positive
};
// The pose the core's model assumes for an action: the action cell's centre,
// looking along its heading.
CameraPose2D cameraPoseForAction(const GridGeometry& grid, const SensingAction& action);

// The sensing action a camera pose stands for (for a pose from tf): the cell
// it is in and the heading nearest its yaw; nothing off the grid or for a
// non-finite pose.
std::optional<SensingAction> actionForPose(const GridGeometry& grid, const CameraPose2D& camera);

struct MeasurementBuilderParams {
  FovParams fov;
  // Paper eq. 2: add N(0, r_u^2) along the line of sight to each detection's
  // range. For a simulated perfect depth map; off for a real depth sensor,
  // which is noisy already.
  bool add_range_noise = false;
  LocationNoiseModel range_noise;  // r_u [cells]
  std::string validate() const;
};

enum class Placement {
  kInView,      // landed in a cell of the action's field of view
  kNoRange,     // no valid depth in the box: cannot be placed
  kBehind,      // noisy range <= 0: perceived behind the camera
  kOffGrid,     // landed outside the grid
  kOutsideFov,  // landed in a grid cell outside the field of view
};
const char* toString(Placement placement);

struct PlacedDetection {
  LocatedDetection located;
  std::optional<double> perceived_range_m;  // [m] range after the noise model
  int cell = -1;                            // landing cell, -1 when none
  Placement placement = Placement::kNoRange;
};

struct MeasurementResult {
  Measurement measurement;
  std::vector<PlacedDetection> placed;  // one per located detection, same order
};

// The Measurement of `action`: rows are fieldOfView(grid, action, fov) (same
// cells, order and ranges as the core's SimulatedSensor); y of a row is the
// highest confidence of the detections landing in that cell, 0 when none
// did. `rng` is needed only with add_range_noise. Throws PerceptionError on
// an invalid grid, action or params.
MeasurementResult buildMeasurement(const GridGeometry& grid, const SensingAction& action,
                                   const CameraPose2D& camera,
                                   const std::vector<LocatedDetection>& detections,
                                   const MeasurementBuilderParams& params, int agent_id,
                                   uint64_t sequence, Rng* rng);

}  // namespace unik::perception
