#pragma once
// Is a detection the size and place of a standing person? The depth image
// gives the detected object's distance; with the camera's intrinsics and
// mount that turns the box into metres: how tall the object is and how far
// its bottom is above the (flat) ground the camera stands on. A box of a
// person's pixel size on a trunk 15 m away is 5 m tall; a "person" on a
// tree's crown floats metres above the ground. Neither needs the image.
#include <optional>
#include <string>

#include "unik_search/perception/camera.hpp"
#include "unik_search/perception/measurement_builder.hpp"
#include "unik_search/perception/tiling.hpp"

namespace unik::perception {

struct PersonCheckParams {
  bool enabled = false;
  // [m] a box's metric height outside [min, max] is no standing person.
  // People are 1.5-2.0 m (children less); YOLO's boxes are within about
  // 10 % of the person; a person hidden below the waist gives a shorter box.
  double min_height_m = 1.0;
  double max_height_m = 2.6;
  // [m] the box's bottom more than this above or below the camera's flat
  // ground at the object's distance is not standing on it. Undulating
  // ground moves people up to twice its amplitude against that plane, and a
  // person hidden behind a bush shows only its upper part.
  double max_ground_gap_m = 1.5;
  std::string validate() const;
};

// The box in metres, from its depth statistic (LocatedDetection::depth_m),
// as a vertical object at that distance.
struct PersonShape {
  std::optional<double> forward_m;        // [m] horizontal distance along the heading
  std::optional<double> height_m;         // [m] top to bottom of the box at that distance
  std::optional<double> bottom_height_m;  // [m] the box's bottom above the camera's ground plane
};

// Top and bottom are the box's outer pixel edges (rows y - 0.5 and
// y + height - 0.5 in the pixel-centre convention), so on a level camera
// height_m = box.height * z / fy for planar depth z. Empty fields without a
// depth or for an object not in front of the camera.
PersonShape measurePersonShape(const LocatedDetection& located, const CameraIntrinsics& k, DepthKind depth_kind,
                               const CameraMount& mount);

enum class PersonVerdict {
  kPerson,    // within every limit, or no depth to judge by (kept)
  kTooShort,  // height_m < min_height_m
  kTooTall,   // height_m > max_height_m
  kOffGround, // |bottom_height_m| > max_ground_gap_m
};
const char* toString(PersonVerdict verdict);

// The verdict of `shape` by the limits (whether or not params.enabled).
PersonVerdict judgePersonShape(const PersonShape& shape, const PersonCheckParams& params);

}  // namespace unik::perception
