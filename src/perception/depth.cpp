#include "unik_search/perception/depth.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "unik_search/perception/error.hpp"

namespace unik::perception {

std::string BoxDepthParams::validate() const {
  if (!(region_bottom_fraction > 0.0 && region_bottom_fraction <= 1.0)) {
    return "region_bottom_fraction must be in (0, 1], got " + std::to_string(region_bottom_fraction);
  }
  if (!(near_percentile >= 0.0 && near_percentile <= 1.0)) {
    return "near_percentile must be in [0, 1], got " + std::to_string(near_percentile);
  }
  if (!(cluster_tolerance_m >= 0.0) || !std::isfinite(cluster_tolerance_m) ||
      !(cluster_tolerance_relative >= 0.0) || !std::isfinite(cluster_tolerance_relative)) {
    return "cluster tolerances must be >= 0, got " + std::to_string(cluster_tolerance_m) + " m and " +
           std::to_string(cluster_tolerance_relative);
  }
  if (!(min_valid_depth_m >= 0.0 && min_valid_depth_m < max_valid_depth_m)) {
    return "valid depth range [" + std::to_string(min_valid_depth_m) + ", " +
           std::to_string(max_valid_depth_m) + ") m is empty or negative";
  }
  if (min_valid_pixels < 1) return "min_valid_pixels must be >= 1, got " + std::to_string(min_valid_pixels);
  return {};
}

bool isValidDepth(float depth_m, const BoxDepthParams& params) {
  return std::isfinite(depth_m) && depth_m >= params.min_valid_depth_m &&
         depth_m < params.max_valid_depth_m;
}

std::optional<double> boxDepth(const cv::Mat& depth_m, const cv::Rect& box,
                               const BoxDepthParams& params) {
  if (depth_m.empty()) return std::nullopt;
  if (depth_m.type() != CV_32FC1) {
    throw PerceptionError("depth image must be CV_32FC1 in metres (32FC1), got OpenCV type " +
                          std::to_string(depth_m.type()) + " with " +
                          std::to_string(depth_m.channels()) + " channel(s)");
  }
  const int rows = static_cast<int>(std::ceil(params.region_bottom_fraction * box.height));
  const cv::Rect region = cv::Rect(box.x, box.y, box.width, std::max(1, rows)) &
                          cv::Rect(0, 0, depth_m.cols, depth_m.rows);
  if (region.empty()) return std::nullopt;
  std::vector<float> valid;
  valid.reserve(static_cast<size_t>(region.area()));
  for (int r = region.y; r < region.y + region.height; ++r) {
    const float* row = depth_m.ptr<float>(r);
    for (int c = region.x; c < region.x + region.width; ++c) {
      if (isValidDepth(row[c], params)) valid.push_back(row[c]);
    }
  }
  if (static_cast<int>(valid.size()) < params.min_valid_pixels) return std::nullopt;
  const size_t k = std::min(valid.size() - 1, static_cast<size_t>(std::floor(
                                                  params.near_percentile * (valid.size() - 1) + 0.5)));
  std::nth_element(valid.begin(), valid.begin() + static_cast<std::ptrdiff_t>(k), valid.end());
  const float near = valid[k];
  const double limit = near + std::max(params.cluster_tolerance_m, params.cluster_tolerance_relative * near);
  std::vector<float> cluster;
  for (float v : valid) {
    if (v >= near && v <= limit) cluster.push_back(v);
  }
  // The upper median of the cluster (it holds at least `near` itself).
  const auto mid = cluster.begin() + static_cast<std::ptrdiff_t>(cluster.size() / 2);
  std::nth_element(cluster.begin(), mid, cluster.end());
  return static_cast<double>(*mid);
}

cv::Mat depthFromMillimetres(const cv::Mat& depth_mm) {
  if (depth_mm.type() != CV_16UC1) {
    throw PerceptionError("depthFromMillimetres: expected CV_16UC1 (16UC1), got OpenCV type " +
                          std::to_string(depth_mm.type()));
  }
  cv::Mat metres(depth_mm.size(), CV_32FC1);
  for (int r = 0; r < depth_mm.rows; ++r) {
    const uint16_t* in = depth_mm.ptr<uint16_t>(r);
    float* out = metres.ptr<float>(r);
    for (int c = 0; c < depth_mm.cols; ++c) {
      out[c] = in[c] == 0 ? std::numeric_limits<float>::quiet_NaN() : 0.001f * in[c];
    }
  }
  return metres;
}

}  // namespace unik::perception
