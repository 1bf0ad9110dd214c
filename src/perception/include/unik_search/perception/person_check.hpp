#pragma once
// Is a detection the size and place of a standing person? The depth image
// gives the detected object's distance; with the camera's intrinsics and
// mount that turns the box into metres: how tall the object is, and how far
// its top and bottom are above the (flat) ground the camera stands on. A
// "person" on a rock or bush ends well below a person's head; a box of a
// person's pixel size on something 120 m away is 4 m tall; one on a
// tree's crown floats metres above the ground. None of it needs the image.
#include <optional>
#include <string>

#include "unik_search/perception/camera.hpp"
#include "unik_search/perception/measurement_builder.hpp"
#include "unik_search/perception/tiling.hpp"

namespace unik::perception {

// detector_node's default, and so unik_render's and unik_calibrate's: on,
// measured better with trees and the same on the bare lawn
// (docs/perception/far_sight.md); the library's default stays off.
constexpr bool kDetectorNodePersonCheck = true;

struct PersonCheckParams {
  bool enabled = false;
  // [m] a box's metric height outside [min, max] is no standing person.
  // YOLOv3-tiny boxes only the torso of many small people (0.2-1.7 m
  // measured on 1.75 m people 1-5 cells away, median 0.8 m; the UE4 images
  // alike), so there is no lower bound by default; nobody is 2.6 m tall.
  double min_height_m = 0.0;
  double max_height_m = 2.6;
  // [m] the box's top at least this above the camera's flat ground: a
  // standing person's head or shoulders are 1.2-1.9 m high (measured box
  // tops: 1.0-1.6 m for 90 % of the people), rocks and bushes 0.4-1.2 m.
  // A person hidden below the waist keeps its top. On undulating ground a
  // person stands below the camera's plane: judgePersonShape lowers this by
  // the ground relief.
  double min_top_height_m = 0.8;
  // [m] the box's bottom more than this above or below the camera's flat
  // ground at the object's distance is not standing on it (a torso box ends
  // about 0.5 m up, a person behind a bush at the bush's top).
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
  kTooLow,    // bottom_height_m + height_m < min_top_height_m: no head up there
  kOffGround, // |bottom_height_m| > max_ground_gap_m
};
const char* toString(PersonVerdict verdict);

// The verdict of `shape` by the limits (whether or not params.enabled). The
// person's ground may lie up to `ground_relief_m` [m] above or below the
// camera's plane (TilingParams::ground_relief_m, the terrain's relief): the
// top limit drops and the ground gap widens by as much.
PersonVerdict judgePersonShape(const PersonShape& shape, const PersonCheckParams& params, double ground_relief_m = 0.0);

}  // namespace unik::perception
