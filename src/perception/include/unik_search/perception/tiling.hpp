#pragma once
// Far sight: tiled detection on the horizon band. People 2-5 cells away
// stand in a thin band of rows near the horizon (15-40 px tall at 15 m
// cells, 1280x720, 90 deg); the band follows from the camera's height,
// pitch and intrinsics by ground-plane geometry. The band is cut into
// overlapping tiles that the network sees enlarged, so a far person is big
// enough for it; the whole frame at the normal input size still finds the
// near people. Detections of all runs are merged across tile borders.
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "unik_search/perception/camera.hpp"
#include "unik_search/perception/detector.hpp"

namespace unik::perception {

// The camera's height above a flat ground and its pitch.
struct CameraMount {
  double height_m = 1.8;   // [m] optical centre above the ground
  double pitch_rad = 0.0;  // [rad] optical axis below the horizontal (down positive)
};

// detector_node's default, and so unik_detect's, unik_render's and
// unik_calibrate's: on, measured better (docs/perception/far_sight.md). The
// library's TilingParams default stays off, the full frame alone.
constexpr bool kDetectorNodeTiles = true;

struct TilingParams {
  bool enabled = false;
  double near_cells = 2.0;        // [cells] band from people this far ...
  double far_cells = 5.0;         // [cells] ... to this far (ground range)
  double person_height_m = 1.75;  // [m] the head row of the band's far edge
  // [m] people stand on ground up to this much above or below the camera's
  // (undulating terrain); the band grows to hold them. 0: flat ground.
  double ground_relief_m = 0.0;
  int margin_px = 6;              // [px] added above and below the band
  int tile_width_px = 320;        // [px] of the source image (the last tiles may overlap more)
  int overlap_px = 48;            // [px] at least this wide; wider than a person in the band
  double scale = 3.0;             // tiles are enlarged this much for the network (input rounded up to 32)
  // Two boxes are one person when their IoU is above the detector's NMS
  // threshold or the smaller lies this much inside the larger (a tile's box
  // of a person the full frame also found is often a little tighter).
  double containment_threshold = 0.5;
  // [px] a tile's box within this of a tile side that is not the image's
  // border is cut by the tile; the overlap puts the whole person in the
  // neighbouring tile, so the cut box is dropped.
  int edge_margin_px = 2;
  std::string validate() const;
  // validate() and what depends on the camera: ground_relief_m below its
  // height (ground raised that much would be level with the optical centre).
  std::string validate(const CameraMount& mount) const;
};

// Row of the image where a point at `height_m` above the ground and
// `forward_m` ahead (horizontal distance along the optical axis' heading)
// is seen; the row does not depend on the lateral offset. NaN when the
// point is behind the image plane.
double groundRow(const CameraIntrinsics& k, const CameraMount& mount, double forward_m, double height_m);

// The rows [y, y + height) where people whose feet are `near_m` to `far_m`
// away (ground range, anywhere in the horizontal field of view) are seen
// when they stand on ground up to `ground_relief_m` [m] above or below the
// camera's (0: flat; in [0, mount.height_m)), plus the margin, clipped to
// the image; empty when none of it is in view.
cv::Rect horizonBand(const CameraIntrinsics& k, const CameraMount& mount, double near_m, double far_m,
                     double person_height_m, int margin_px, double ground_relief_m);

// Tiles covering the band's width with at least `overlap_px` between
// neighbours, spread evenly so the first starts at the band's left and the
// last ends at its right.
std::vector<cv::Rect> bandTiles(const cv::Rect& band, int tile_width_px, int overlap_px);

// Network input for a tile: the tile enlarged by `scale`, each side rounded
// up to a multiple of 32.
cv::Size tileInputSize(const cv::Size& tile, double scale);

struct TileDetections {
  cv::Rect tile;                     // [px] in the image
  std::vector<Detection> detections; // boxes in image coordinates
};

// The full frame's detections and those of the tiles as one list, strongest
// first: a tile's boxes cut by an inner tile side are dropped, then greedy
// per-class suppression by IoU (> nms_threshold) or containment (>
// containment_threshold), so a person seen by two tiles and the full frame
// is reported once, with its strongest confidence.
std::vector<Detection> mergeTiledDetections(const std::vector<Detection>& full_frame,
                                            const std::vector<TileDetections>& tiles, const cv::Size& image,
                                            double nms_threshold, const TilingParams& params);

struct TiledRun {
  cv::Rect band;                     // empty when the band is out of view
  std::vector<cv::Rect> tiles;
  std::vector<Detection> detections; // merged
};

// Full frame at the detector's input size plus each band tile at
// params.scale, merged. `cell_size_m` turns the band's cells into metres.
TiledRun detectTiled(YoloDetector& detector, const cv::Mat& image, const CameraIntrinsics& k,
                     const CameraMount& mount, double cell_size_m, const TilingParams& params);

}  // namespace unik::perception
