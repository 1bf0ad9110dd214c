#pragma once
// The whole camera sensor: RGB-D frame -> detections -> located detections ->
// the action's Measurement. detector_node, world_node's camera mode,
// unik_calibrate and the tests all call this, so the logic lives once.
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "unik_search/perception/camera.hpp"
#include "unik_search/perception/depth.hpp"
#include "unik_search/perception/detector.hpp"
#include "unik_search/perception/measurement_builder.hpp"
#include "unik_search/perception/person_check.hpp"
#include "unik_search/perception/tiling.hpp"

namespace unik::perception {

struct PipelineParams {
  DetectorParams detector = DetectorParams::yoloV3Tiny(defaultModelDir());
  BoxDepthParams box_depth;
  DepthKind depth_kind = DepthKind::kPlanar;
  MeasurementBuilderParams measurement;
  // Far sight (tiling.hpp): the full frame plus enlarged tiles of the
  // horizon band; off: the full frame only.
  TilingParams tiling;
  // Detections (full frame and tiles) whose box is no standing person's
  // size and place at its depth are left out of the measurement.
  PersonCheckParams person_check;
  std::string validate() const;
};

struct RefusedDetection {
  LocatedDetection located;
  PersonShape shape;
  PersonVerdict verdict = PersonVerdict::kPerson;
};

struct PipelineOutput {
  std::vector<Detection> detections;  // the network's (merged), before the person check
  cv::Rect band;                // the tiled horizon band; empty without tiling
  std::vector<cv::Rect> tiles;  // [px]
  MeasurementResult result;  // measurement + where each detection landed
  std::vector<PersonShape> shapes;  // of each result.placed entry, same order
  std::vector<RefusedDetection> refused;  // by the person check; not in result
};

class DetectionPipeline {
 public:
  // Loads the detector; throws PerceptionError (bad params, model files).
  explicit DetectionPipeline(const PipelineParams& params);

  // `bgr`: 8-bit BGR/BGRA/grey image; `depth_m`: CV_32FC1 [m] of the same
  // size; `intrinsics` of that size. Throws PerceptionError naming what is
  // wrong with the inputs (empty, wrong type, mismatched sizes, bad
  // intrinsics); NaN, inf and zero depths are no returns, never errors.
  PipelineOutput process(const cv::Mat& bgr, const cv::Mat& depth_m, const CameraIntrinsics& intrinsics,
                         const GridGeometry& grid, const SensingAction& action, const CameraPose2D& camera,
                         int agent_id, uint64_t sequence, Rng* rng);
  // The same for a camera at `mount` (height and pitch, for the band of the
  // tiled detection; the other overload assumes CameraMount{}: 1.8 m, level).
  PipelineOutput process(const cv::Mat& bgr, const cv::Mat& depth_m, const CameraIntrinsics& intrinsics,
                         const GridGeometry& grid, const SensingAction& action, const CameraPose2D& camera,
                         const CameraMount& mount, int agent_id, uint64_t sequence, Rng* rng);

  const PipelineParams& params() const { return params_; }
  YoloDetector& detector() { return detector_; }

 private:
  PipelineParams params_;
  YoloDetector detector_;
};

}  // namespace unik::perception
