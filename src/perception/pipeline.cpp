#include "unik_search/perception/pipeline.hpp"

#include "unik_search/perception/error.hpp"

namespace unik::perception {
namespace {

std::string sizeText(const cv::Mat& m) { return std::to_string(m.cols) + "x" + std::to_string(m.rows); }

}  // namespace

std::string PipelineParams::validate() const {
  if (std::string e = detector.validate(); !e.empty()) return "detector: " + e;
  if (std::string e = box_depth.validate(); !e.empty()) return "box depth: " + e;
  if (std::string e = measurement.validate(); !e.empty()) return "measurement: " + e;
  if (std::string e = tiling.validate(); !e.empty()) return e;
  if (std::string e = person_check.validate(); !e.empty()) return e;
  return {};
}

DetectionPipeline::DetectionPipeline(const PipelineParams& params)
    : params_(params), detector_(params.detector) {
  if (const std::string e = params.validate(); !e.empty()) throw PerceptionError(e);
}

PipelineOutput DetectionPipeline::process(const cv::Mat& bgr, const cv::Mat& depth_m,
                                          const CameraIntrinsics& intrinsics, const GridGeometry& grid,
                                          const SensingAction& action, const CameraPose2D& camera,
                                          int agent_id, uint64_t sequence, Rng* rng) {
  return process(bgr, depth_m, intrinsics, grid, action, camera, CameraMount{}, agent_id, sequence, rng);
}

PipelineOutput DetectionPipeline::process(const cv::Mat& bgr, const cv::Mat& depth_m,
                                          const CameraIntrinsics& intrinsics, const GridGeometry& grid,
                                          const SensingAction& action, const CameraPose2D& camera,
                                          const CameraMount& mount, int agent_id, uint64_t sequence, Rng* rng) {
  if (bgr.empty()) throw PerceptionError("empty colour image");
  if (depth_m.empty()) throw PerceptionError("empty depth image");
  if (depth_m.type() != CV_32FC1) {
    throw PerceptionError("depth image must be CV_32FC1 in metres, got OpenCV type " + std::to_string(depth_m.type()));
  }
  if (bgr.size() != depth_m.size()) {
    throw PerceptionError("colour image is " + sizeText(bgr) + " but depth image is " + sizeText(depth_m) +
                          " (not registered to the same camera?)");
  }
  if (const std::string e = intrinsics.validate(); !e.empty()) throw PerceptionError(e);
  if (intrinsics.width != bgr.cols || intrinsics.height != bgr.rows) {
    throw PerceptionError("camera intrinsics are for " + std::to_string(intrinsics.width) + "x" +
                          std::to_string(intrinsics.height) + " but the images are " + sizeText(bgr));
  }
  PipelineOutput out;
  if (params_.tiling.enabled) {
    TiledRun run = detectTiled(detector_, bgr, intrinsics, mount, grid.cell_size_m, params_.tiling);
    out.detections = std::move(run.detections);
    out.band = run.band;
    out.tiles = std::move(run.tiles);
  } else {
    out.detections = detector_.detect(bgr);
  }
  std::vector<LocatedDetection> kept;
  for (LocatedDetection& l :
       locateDetections(out.detections, depth_m, intrinsics, params_.depth_kind, params_.box_depth)) {
    const PersonShape shape = measurePersonShape(l, intrinsics, params_.depth_kind, mount);
    const PersonVerdict verdict = judgePersonShape(shape, params_.person_check, params_.tiling.ground_relief_m);
    if (params_.person_check.enabled && verdict != PersonVerdict::kPerson) {
      out.refused.push_back({std::move(l), shape, verdict});
    } else {
      kept.push_back(std::move(l));
      out.shapes.push_back(shape);
    }
  }
  out.result = buildMeasurement(grid, action, camera, kept, params_.measurement, agent_id, sequence, rng);
  return out;
}

}  // namespace unik::perception
