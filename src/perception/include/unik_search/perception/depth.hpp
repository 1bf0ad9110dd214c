#pragma once
// The depth of a detected object from the depth pixels inside its box.
#include <optional>
#include <string>

#include <opencv2/core.hpp>

namespace unik::perception {

// How the depth of an object comes from the depth pixels of its box.
//
// A person's box also holds background (beside the head, between arms and
// legs: farther away, and most of the box for a person with arms spread) and
// ground (below the feet: nearer). Above the feet the person is the nearest
// surface, so: take the box's upper part (dropping the feet and the ground in
// front of them), find the near end of its valid depths (a low percentile,
// not the minimum, so a few stray pixels do not count), and return the median
// of the pixels within a tolerance of it: the person's surface, whatever
// share of the box it fills and wherever in the box it stands. A plain median
// of the box fails for T-posed or thin far people, and a fixed central window
// fails for boxes that sit off-centre on small far people (both seen on the
// UE4 images).
struct BoxDepthParams {
  double region_bottom_fraction = 0.8;  // (0, 1]: use the box's rows above this share of its height
  double near_percentile = 0.05;        // [0, 1]: the near end of the valid depths
  double cluster_tolerance_m = 0.5;     // [m] pixels within max(this, relative * near) of the near end
  double cluster_tolerance_relative = 0.05;  // share of the near depth
  double min_valid_depth_m = 0.05;      // [m] below this: no return
  // [m] at or above this: no return. AirSim writes 65504 (float16's largest
  // value) for sky and far background.
  double max_valid_depth_m = 65000.0;
  int min_valid_pixels = 4;  // fewer valid pixels in the region: no depth
  std::string validate() const;
};

// Valid depth for a pixel value: finite and within the params' limits.
bool isValidDepth(float depth_m, const BoxDepthParams& params);

// The depth [m] of the object in `box` of a CV_32FC1 depth image [m], or
// nothing when the region holds too few valid pixels (sky, no returns). The box is
// clipped to the image. Throws PerceptionError for a depth image of another
// type.
std::optional<double> boxDepth(const cv::Mat& depth_m, const cv::Rect& box,
                               const BoxDepthParams& params);

// CV_32FC1 depth in metres from a CV_16UC1 image in millimetres (the other
// REP 118 encoding); 0 (no return) becomes NaN.
cv::Mat depthFromMillimetres(const cv::Mat& depth_mm);

}  // namespace unik::perception
