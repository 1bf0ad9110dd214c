#include "unik_search/perception/tiling.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "unik_search/perception/error.hpp"

namespace unik::perception {
namespace {

int roundUpTo32(double px) { return std::max(32, static_cast<int>(std::ceil(px / 32.0)) * 32); }

// The part of `box` inside `other`, as a share of the smaller of the two.
double containment(const cv::Rect& a, const cv::Rect& b) {
  const double inter = (a & b).area();
  const double smaller = std::min(a.area(), b.area());
  return smaller > 0 ? inter / smaller : 0.0;
}

double iou(const cv::Rect& a, const cv::Rect& b) {
  const double inter = (a & b).area();
  const double uni = a.area() + b.area() - inter;
  return uni > 0 ? inter / uni : 0.0;
}

// True when the box reaches a side of the tile that is not the image's own
// border: the tile cut it.
bool cutByTile(const cv::Rect& box, const cv::Rect& tile, const cv::Size& image, int margin) {
  const bool left = tile.x > 0 && box.x <= tile.x + margin;
  const bool right = tile.x + tile.width < image.width && box.x + box.width >= tile.x + tile.width - margin;
  const bool top = tile.y > 0 && box.y <= tile.y + margin;
  const bool bottom = tile.y + tile.height < image.height && box.y + box.height >= tile.y + tile.height - margin;
  return left || right || top || bottom;
}

}  // namespace

std::string TilingParams::validate() const {
  if (!(near_cells >= 0.0 && far_cells > near_cells && far_cells < 1000.0)) {
    return "tiles: need 0 <= near_cells < far_cells < 1000, got " + std::to_string(near_cells) + " and " +
           std::to_string(far_cells);
  }
  if (!(person_height_m > 0.0 && person_height_m < 10.0)) return "tiles: person_height_m must be in (0, 10) m";
  if (!(ground_relief_m >= 0.0 && std::isfinite(ground_relief_m))) {
    return "tiles: ground_relief_m must be a finite number >= 0 m, got " + std::to_string(ground_relief_m);
  }
  if (margin_px < 0 || margin_px > 1000) return "tiles: margin_px must be in [0, 1000]";
  if (tile_width_px < 32 || tile_width_px > 4096) return "tiles: tile_width_px must be in [32, 4096]";
  if (overlap_px < 0 || overlap_px >= tile_width_px) return "tiles: overlap_px must be in [0, tile_width_px)";
  if (!(scale >= 1.0 && scale <= 8.0)) return "tiles: scale must be in [1, 8], got " + std::to_string(scale);
  if (!(containment_threshold > 0.0 && containment_threshold <= 1.0)) {
    return "tiles: containment_threshold must be in (0, 1]";
  }
  if (edge_margin_px < 0 || edge_margin_px > overlap_px) return "tiles: edge_margin_px must be in [0, overlap_px]";
  return {};
}

std::string TilingParams::validate(const CameraMount& mount) const {
  if (std::string e = validate(); !e.empty()) return e;
  if (!(ground_relief_m < mount.height_m)) {
    std::ostringstream e;
    e << "tiles: ground_relief_m (" << ground_relief_m << " m) must be below the camera height (" << mount.height_m
      << " m)";
    return e.str();
  }
  return {};
}

double groundRow(const CameraIntrinsics& k, const CameraMount& mount, double forward_m, double height_m) {
  // Camera frame: z along the optical axis, y down; the axis is pitched
  // down by pitch_rad. A point `drop` below the optical centre and
  // `forward_m` ahead has z = f cos(p) + drop sin(p), y = drop cos(p) - f sin(p).
  const double drop = mount.height_m - height_m;
  const double c = std::cos(mount.pitch_rad), s = std::sin(mount.pitch_rad);
  const double z = forward_m * c + drop * s;
  if (!(z > 1e-9)) return std::numeric_limits<double>::quiet_NaN();
  return k.cy + k.fy * (drop * c - forward_m * s) / z;
}

cv::Rect horizonBand(const CameraIntrinsics& k, const CameraMount& mount, double near_m, double far_m,
                     double person_height_m, int margin_px, double ground_relief_m) {
  // A person at ground range r and bearing b stands r cos(b) ahead: the
  // nearest forward distance is at the image's widest bearing.
  const double half_fov = std::max(std::atan2(k.cx, k.fx), std::atan2(k.width - 1 - k.cx, k.fx));
  const double forwards[] = {std::max(near_m * std::cos(half_fov), 0.1), std::max(far_m, 0.1)};
  double top = std::numeric_limits<double>::infinity(), bottom = -top;
  // A point `height` above ground raised by `relief` is `height + relief`
  // above the camera's ground. Along a vertical segment of fixed forward
  // distance the row is monotone, and along the ground it is monotone in
  // the distance: the extremes are at the ends, the feet on the lowest
  // ground and the head on the highest.
  for (double f : forwards) {
    for (double h : {-ground_relief_m, person_height_m + ground_relief_m}) {
      const double v = groundRow(k, mount, f, h);
      if (std::isnan(v)) continue;
      top = std::min(top, v);
      bottom = std::max(bottom, v);
    }
  }
  if (!(top <= bottom)) return {};
  const int y0 = std::max(0, static_cast<int>(std::floor(top)) - margin_px);
  const int y1 = std::min(k.height, static_cast<int>(std::ceil(bottom)) + 1 + margin_px);
  if (y1 <= y0) return {};
  return cv::Rect(0, y0, k.width, y1 - y0);
}

std::vector<cv::Rect> bandTiles(const cv::Rect& band, int tile_width_px, int overlap_px) {
  std::vector<cv::Rect> tiles;
  if (band.empty()) return tiles;
  if (tile_width_px >= band.width) return {band};
  const int stride = tile_width_px - overlap_px;
  const int count = static_cast<int>(std::ceil(static_cast<double>(band.width - overlap_px) / stride));
  const int n = std::max(2, count);
  for (int i = 0; i < n; ++i) {
    const int x = band.x + static_cast<int>(std::lround(static_cast<double>(i) * (band.width - tile_width_px) / (n - 1)));
    tiles.emplace_back(x, band.y, tile_width_px, band.height);
  }
  return tiles;
}

cv::Size tileInputSize(const cv::Size& tile, double scale) {
  return {roundUpTo32(tile.width * scale), roundUpTo32(tile.height * scale)};
}

std::vector<Detection> mergeTiledDetections(const std::vector<Detection>& full_frame,
                                            const std::vector<TileDetections>& tiles, const cv::Size& image,
                                            double nms_threshold, const TilingParams& params) {
  std::vector<Detection> pool = full_frame;
  for (const TileDetections& t : tiles) {
    for (const Detection& d : t.detections) {
      if (!cutByTile(d.box, t.tile, image, params.edge_margin_px)) pool.push_back(d);
    }
  }
  std::stable_sort(pool.begin(), pool.end(),
                   [](const Detection& a, const Detection& b) { return a.confidence > b.confidence; });
  std::vector<Detection> kept;
  for (const Detection& d : pool) {
    const bool duplicate = std::any_of(kept.begin(), kept.end(), [&](const Detection& k) {
      return k.class_id == d.class_id &&
             (iou(k.box, d.box) > nms_threshold || containment(k.box, d.box) > params.containment_threshold);
    });
    if (!duplicate) kept.push_back(d);
  }
  return kept;
}

TiledRun detectTiled(YoloDetector& detector, const cv::Mat& image, const CameraIntrinsics& k,
                     const CameraMount& mount, double cell_size_m, const TilingParams& params) {
  if (const std::string e = params.validate(mount); !e.empty()) throw PerceptionError(e);
  if (image.cols != k.width || image.rows != k.height) {
    throw PerceptionError("tiled detection: the image is " + std::to_string(image.cols) + "x" +
                          std::to_string(image.rows) + " but the intrinsics are for " + std::to_string(k.width) +
                          "x" + std::to_string(k.height));
  }
  TiledRun run;
  const std::vector<Detection> full = detector.detect(image);
  run.band = horizonBand(k, mount, params.near_cells * cell_size_m, params.far_cells * cell_size_m,
                         params.person_height_m, params.margin_px, params.ground_relief_m);
  run.tiles = bandTiles(run.band, params.tile_width_px, params.overlap_px);
  // All tiles have the band's height and, but for a band narrower than a
  // tile, the same width: one batch, one network plan.
  std::vector<TileDetections> per_tile;
  if (!run.tiles.empty()) {
    std::vector<cv::Mat> crops;
    for (const cv::Rect& tile : run.tiles) crops.push_back(image(tile));
    std::vector<std::vector<Detection>> found =
        detector.detectBatch(crops, tileInputSize(run.tiles.front().size(), params.scale));
    for (size_t i = 0; i < run.tiles.size(); ++i) {
      TileDetections t{run.tiles[i], std::move(found[i])};
      for (Detection& d : t.detections) d.box += run.tiles[i].tl();
      per_tile.push_back(std::move(t));
    }
  }
  run.detections = mergeTiledDetections(full, per_tile, image.size(), detector.params().nms_threshold, params);
  return run;
}

}  // namespace unik::perception
