#include "unik_search/perception/renderer.hpp"

#include <stdlib.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "unik_search/core/rng.hpp"
#include "unik_search/perception/error.hpp"

namespace unik::perception {
namespace {

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// Decompresses a .gz file into a new temporary file and returns its path.
std::string gunzipToTemp(const std::string& path) {
  gzFile in = gzopen(path.c_str(), "rb");
  if (in == nullptr) throw PerceptionError("cannot open compressed video '" + path + "'");
  const char* tmpdir = std::getenv("TMPDIR");
  std::string templ = std::string(tmpdir && tmpdir[0] ? tmpdir : "/tmp") + "/unik_video_XXXXXX.avi";
  std::vector<char> name(templ.begin(), templ.end());
  name.push_back('\0');
  const int fd = mkstemps(name.data(), 4);
  if (fd < 0) {
    gzclose(in);
    throw PerceptionError("cannot create a temporary file to decompress '" + path + "'");
  }
  std::vector<char> buffer(1 << 16);
  int n = 0;
  bool ok = true;
  while ((n = gzread(in, buffer.data(), static_cast<unsigned>(buffer.size()))) > 0) {
    if (::write(fd, buffer.data(), static_cast<size_t>(n)) != n) ok = false;
  }
  if (n < 0) ok = false;
  gzclose(in);
  ::close(fd);
  if (!ok) {
    std::remove(name.data());
    throw PerceptionError("cannot decompress '" + path + "' (corrupt gzip data or full disk)");
  }
  return name.data();
}

// Per-pixel, per-channel median of 8-bit BGR frames: the empty scene.
cv::Mat medianImage(const std::vector<cv::Mat>& frames) {
  cv::Mat out(frames[0].size(), CV_8UC3);
  std::vector<uint8_t> values(frames.size());
  const int cols = frames[0].cols * 3;
  for (int r = 0; r < out.rows; ++r) {
    uint8_t* dst = out.ptr<uint8_t>(r);
    for (int c = 0; c < cols; ++c) {
      for (size_t f = 0; f < frames.size(); ++f) values[f] = frames[f].ptr<uint8_t>(r)[c];
      std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
      dst[c] = values[values.size() / 2];
    }
  }
  return out;
}

// Smooth pseudo-random value in [-1, 1] from an integer lattice point.
double latticeNoise(int64_t x, int64_t y, uint64_t seed) {
  uint64_t h = deriveSeed(seed, static_cast<uint64_t>(x), static_cast<uint64_t>(y));
  return static_cast<double>(h >> 11) * 0x1.0p-52 - 1.0;
}

// Bilinearly interpolated lattice noise in [-1, 1]; (x, y) in lattice units.
double valueNoise(double x, double y, uint64_t seed) {
  const double fx = std::floor(x), fy = std::floor(y);
  const int64_t ix = static_cast<int64_t>(fx), iy = static_cast<int64_t>(fy);
  const double tx = x - fx, ty = y - fy;
  const double a = latticeNoise(ix, iy, seed), b = latticeNoise(ix + 1, iy, seed);
  const double c = latticeNoise(ix, iy + 1, seed), d = latticeNoise(ix + 1, iy + 1, seed);
  return (a * (1 - tx) + b * tx) * (1 - ty) + (c * (1 - tx) + d * tx) * ty;
}

// Where a map point at height h is seen; z is its planar depth [m].
struct Projected {
  double z, x;  // [m] forward and to the right of the camera
};
Projected toCamera(const Eigen::Vector2d& p, const CameraPose2D& camera) {
  const Eigen::Vector2d d = p - camera.position_m;
  const Eigen::Vector2d forward(std::cos(camera.yaw_rad), std::sin(camera.yaw_rad));
  const Eigen::Vector2d right(std::sin(camera.yaw_rad), -std::cos(camera.yaw_rad));
  return {d.dot(forward), d.dot(right)};
}

void writePixel(RgbdFrame* frame, int u, int v, const cv::Vec3d& colour, double depth) {
  frame->bgr.at<cv::Vec3b>(v, u) = cv::Vec3b(cv::saturate_cast<uint8_t>(colour[0]),
                                             cv::saturate_cast<uint8_t>(colour[1]),
                                             cv::saturate_cast<uint8_t>(colour[2]));
  frame->depth_m.at<float>(v, u) = static_cast<float>(depth);
}

// A vertical cylinder (trunk, post) of radius r from height h0 to h1,
// shaded round, with vertical bark streaks.
void drawCylinder(const Projected& c, double r, double h0, double h1, const cv::Vec3d& colour, uint64_t seed,
                  const CameraIntrinsics& k, double camera_height_m, RgbdFrame* frame) {
  const double half_pixel_m = 0.5 * c.z / k.fx;  // thin far posts still cover a column
  const double reach = std::max(r, half_pixel_m);
  const int u0 = std::max(0, static_cast<int>(std::floor(k.cx + k.fx * (c.x - reach) / c.z)));
  const int u1 = std::min(k.width - 1, static_cast<int>(std::ceil(k.cx + k.fx * (c.x + reach) / c.z)));
  const int v0 = std::max(0, static_cast<int>(std::floor(k.cy + k.fy * (camera_height_m - h1) / c.z)));
  const int v1 = std::min(k.height - 1, static_cast<int>(std::ceil(k.cy + k.fy * (camera_height_m - h0) / c.z)));
  for (int u = u0; u <= u1; ++u) {
    const double dx = (u - k.cx) * c.z / k.fx - c.x;
    if (std::abs(dx) > reach) continue;
    const double across = std::min(1.0, std::abs(dx) / r);
    const double depth = c.z - r * std::sqrt(1.0 - across * across);
    const double shade = 0.55 + 0.45 * std::sqrt(1.0 - across * across);
    for (int v = v0; v <= v1; ++v) {
      const double h = camera_height_m - (v - k.cy) * c.z / k.fy;
      if (h < h0 || h > h1 || !(depth < frame->depth_m.at<float>(v, u))) continue;
      const double bark = 1.0 + 0.18 * valueNoise(dx / 0.04, h / 0.4, seed);
      writePixel(frame, u, v, colour * (shade * bark), depth);
    }
  }
}

// An ellipsoid (crown, bush, rock) centred at height hc, semi-axes a
// (horizontal) and b (vertical), drawn above `floor_m` only (the ground at
// its base, lower on a slope); `gaps` in [0, 1] opens holes between leaves,
// more towards the rim. Heights are from the object's base, as
// camera_height_m.
void drawEllipsoid(const Projected& c, double hc, double a, double b, const cv::Vec3d& colour, double gaps,
                   uint64_t seed, const CameraIntrinsics& k, double camera_height_m, double floor_m,
                   RgbdFrame* frame) {
  const int u0 = std::max(0, static_cast<int>(std::floor(k.cx + k.fx * (c.x - a) / c.z)));
  const int u1 = std::min(k.width - 1, static_cast<int>(std::ceil(k.cx + k.fx * (c.x + a) / c.z)));
  const int v0 = std::max(0, static_cast<int>(std::floor(k.cy + k.fy * (camera_height_m - hc - b) / c.z)));
  const int v1 = std::min(k.height - 1,
                          static_cast<int>(std::ceil(k.cy + k.fy * (camera_height_m - std::max(floor_m, hc - b)) / c.z)));
  for (int v = v0; v <= v1; ++v) {
    const double dh = camera_height_m - (v - k.cy) * c.z / k.fy - hc;
    if (hc + dh < floor_m) continue;
    for (int u = u0; u <= u1; ++u) {
      const double dx = (u - k.cx) * c.z / k.fx - c.x;
      const double q = (dx / a) * (dx / a) + (dh / b) * (dh / b);
      if (q >= 1.0) continue;
      if (gaps > 0.0 && valueNoise(dx / 0.35 + 17.3, dh / 0.35, seed) > 1.0 - gaps * (0.3 + 0.7 * q)) continue;
      const double depth = c.z - a * std::sqrt(1.0 - q);
      if (!(depth < frame->depth_m.at<float>(v, u))) continue;
      const double shade = 0.7 + 0.3 * (0.5 + 0.5 * dh / b);  // lit from above
      const double leaves = 1.0 + 0.22 * valueNoise(dx / 0.12, dh / 0.12, seed + 1);
      writePixel(frame, u, v, colour * (shade * leaves), depth);
    }
  }
}

cv::Vec3d bgr(const Eigen::Vector3d& colour) { return cv::Vec3d(colour.x(), colour.y(), colour.z()); }

// The object stands on the ground at its base: `eye_above_base_m` is the
// camera's height above that ground. On a slope it reaches down to where the
// ground is lowest under it, and the ground hides what is below the surface
// in front.
void drawObject(const SceneryObject& o, const CameraPose2D& camera, const CameraIntrinsics& k,
                double eye_above_base_m, const TerrainHeightField& terrain, RgbdFrame* frame) {
  const Projected c = toCamera(o.position_m, camera);
  const double extent = std::max(o.radius_m, o.crown_radius_m);
  if (c.z < 0.5 + extent) return;  // behind or around the camera
  for (const SceneryPart& part : sceneryParts(o, terrain)) {
    if (part.shape == SceneryPart::Shape::kCylinder) {
      drawCylinder(c, part.radius_m, part.bottom_m, part.top_m, bgr(part.colour), o.texture_seed, k, eye_above_base_m,
                   frame);
    } else {
      drawEllipsoid(c, part.centre_m, part.radius_m, part.half_height_m, bgr(part.colour), part.leaf_gaps,
                    o.texture_seed, k, eye_above_base_m, part.floor_m, frame);
    }
  }
}

// Shadows of trees and bushes on the grass: ellipses displaced away from
// the sun, darkening the ground only (drawn before the scenery).
void drawShadows(const std::vector<SceneryObject>& objects, const CameraPose2D& camera, const CameraIntrinsics& k,
                 double eye_height_m, const TerrainHeightField& terrain, double sun_azimuth, double shadow_per_height,
                 RgbdFrame* frame) {
  cv::Mat mask(frame->bgr.size(), CV_8UC1, cv::Scalar(0));
  const Eigen::Vector2d away(std::cos(sun_azimuth), std::sin(sun_azimuth));
  const Eigen::Vector2d side(-away.y(), away.x());
  bool any = false;
  for (const SceneryObject& o : objects) {
    if (o.kind != SceneryObject::Kind::kTree && o.kind != SceneryObject::Kind::kBush) continue;
    const double top = o.kind == SceneryObject::Kind::kTree ? o.height_m + 0.6 * o.crown_height_m : 0.5 * o.height_m;
    const double r = o.kind == SceneryObject::Kind::kTree ? o.crown_radius_m : o.radius_m;
    const Eigen::Vector2d centre = o.position_m + away * (shadow_per_height * top);
    const double length = r * (1.0 + 0.5 * shadow_per_height);
    std::vector<cv::Point> outline;
    bool in_front = true;
    for (int i = 0; i < 24 && in_front; ++i) {
      const double t = 2.0 * M_PI * i / 24.0;
      const Eigen::Vector2d q = centre + away * (length * std::cos(t)) + side * (r * std::sin(t));
      const Projected p = toCamera(q, camera);
      in_front = p.z > 1.0;
      outline.emplace_back(static_cast<int>(std::lround(k.cx + k.fx * p.x / p.z)),
                           static_cast<int>(std::lround(k.cy + k.fy * (eye_height_m - terrain.height(q)) / p.z)));
    }
    if (!in_front) continue;
    cv::fillConvexPoly(mask, outline, cv::Scalar(255));
    any = true;
  }
  if (!any) return;
  for (int v = 0; v < mask.rows; ++v) {
    const uint8_t* m = mask.ptr<uint8_t>(v);
    cv::Vec3b* rgb = frame->bgr.ptr<cv::Vec3b>(v);
    const float* depth = frame->depth_m.ptr<float>(v);
    for (int u = 0; u < mask.cols; ++u) {
      if (m[u] == 0 || !std::isfinite(depth[u])) continue;
      for (int c = 0; c < 3; ++c) rgb[u][c] = static_cast<uint8_t>(rgb[u][c] * 0.62);
    }
  }
}

}  // namespace

std::string SpriteExtractionParams::validate() const {
  if (background_frames < 3) return "background_frames must be >= 3";
  if (difference_threshold < 1 || difference_threshold > 254) return "difference_threshold must be in [1, 254]";
  if (min_height_px < 8 || max_height_px < min_height_px) return "need 8 <= min_height_px <= max_height_px";
  if (!(min_aspect > 0.0 && max_aspect >= min_aspect)) return "need 0 < min_aspect <= max_aspect";
  if (!(min_fill > 0.0 && min_fill <= 1.0)) return "min_fill must be in (0, 1]";
  if (frame_step < 1) return "frame_step must be >= 1";
  if (max_sprites < 1) return "max_sprites must be >= 1";
  return {};
}

std::string SpriteLibrary::findDefaultVideo() {
  for (const char* candidate : {"/usr/share/doc/opencv-doc/examples/data/vtest.avi",
                                "/usr/share/doc/opencv-doc/examples/data/vtest.avi.gz",
                                "/usr/share/opencv4/samples/data/vtest.avi"}) {
    std::ifstream probe(candidate, std::ios::binary);
    if (probe) return candidate;
  }
  return {};
}

SpriteLibrary::SpriteLibrary(std::vector<PersonSprite> sprites) : sprites_(std::move(sprites)) {}

SpriteLibrary SpriteLibrary::fromVideo(const std::string& path, const SpriteExtractionParams& params) {
  if (const std::string e = params.validate(); !e.empty()) throw PerceptionError("sprite extraction: " + e);
  if (path.empty()) {
    throw PerceptionError("no pedestrian video: install Debian's opencv-doc (scripts/setup does), "
                          "which ships vtest.avi");
  }
  if (!std::ifstream(path, std::ios::binary)) {
    throw PerceptionError("cannot open video '" + path + "' (missing or unreadable; Debian's opencv-doc ships vtest.avi)");
  }
  const bool compressed = endsWith(path, ".gz");
  const std::string video = compressed ? gunzipToTemp(path) : path;
  struct TempRemover {
    std::string path;
    ~TempRemover() {
      if (!path.empty()) std::remove(path.c_str());
    }
  } remover{compressed ? video : std::string()};

  cv::VideoCapture capture(video);
  if (!capture.isOpened()) {
    throw PerceptionError("cannot read video '" + path + "' (missing, or no codec for it)");
  }
  const int reported = static_cast<int>(capture.get(cv::CAP_PROP_FRAME_COUNT));
  const int stride = std::max(1, reported / params.background_frames);
  std::vector<cv::Mat> background_frames;
  cv::Mat frame;
  int frame_count = 0;
  for (; capture.read(frame); ++frame_count) {
    if (frame.type() != CV_8UC3) throw PerceptionError("video '" + path + "' does not decode to 8-bit BGR");
    if (frame_count % stride == 0 && static_cast<int>(background_frames.size()) < params.background_frames) {
      background_frames.push_back(frame.clone());
    }
  }
  if (background_frames.size() < 3) throw PerceptionError("video '" + path + "' has too few frames");
  const cv::Mat background = medianImage(background_frames);
  background_frames.clear();

  capture.release();
  capture.open(video);
  // Candidate frames spread over the whole video (different people, poses),
  // at most one cut-out per frame: the blob that fills its box best.
  const int step = std::max(params.frame_step, frame_count / params.max_sprites);
  std::vector<PersonSprite> sprites;
  const cv::Mat close_kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(7, 7));
  const cv::Mat open_kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(3, 3));
  for (int index = 0; capture.read(frame) && static_cast<int>(sprites.size()) < params.max_sprites; ++index) {
    if (index % step != 0) continue;
    cv::Mat difference;
    cv::absdiff(frame, background, difference);
    std::vector<cv::Mat> channels;
    cv::split(difference, channels);
    cv::Mat foreground = cv::max(cv::max(channels[0], channels[1]), channels[2]) > params.difference_threshold;
    cv::morphologyEx(foreground, foreground, cv::MORPH_CLOSE, close_kernel);
    cv::morphologyEx(foreground, foreground, cv::MORPH_OPEN, open_kernel);
    cv::Mat labels, stats, centroids;
    const int count = cv::connectedComponentsWithStats(foreground, labels, stats, centroids, 8, CV_32S);
    int best_label = -1;
    double best_fill = 0.0;
    cv::Rect best_box;
    for (int label = 1; label < count; ++label) {
      const cv::Rect box(stats.at<int>(label, cv::CC_STAT_LEFT), stats.at<int>(label, cv::CC_STAT_TOP),
                         stats.at<int>(label, cv::CC_STAT_WIDTH), stats.at<int>(label, cv::CC_STAT_HEIGHT));
      const double aspect = static_cast<double>(box.height) / box.width;
      const double fill = static_cast<double>(stats.at<int>(label, cv::CC_STAT_AREA)) / box.area();
      const bool clear_of_border = box.x > 2 && box.y > 2 && box.x + box.width < frame.cols - 2 &&
                                   box.y + box.height < frame.rows - 2;
      if (!clear_of_border || box.height < params.min_height_px || box.height > params.max_height_px ||
          aspect < params.min_aspect || aspect > params.max_aspect || fill < params.min_fill) {
        continue;
      }
      if (fill > best_fill) {
        best_fill = fill;
        best_label = label;
        best_box = box;
      }
    }
    if (best_label < 0) continue;
    PersonSprite sprite;
    sprite.bgr = frame(best_box).clone();
    cv::Mat mask = labels(best_box) == best_label;
    mask.convertTo(sprite.alpha, CV_32F, 1.0 / 255.0);
    // Soft edges, as a camera sees them, and no halo of the old background.
    cv::erode(sprite.alpha, sprite.alpha, open_kernel);
    cv::GaussianBlur(sprite.alpha, sprite.alpha, cv::Size(3, 3), 0.0);
    sprite.source = path + " frame " + std::to_string(index);
    sprites.push_back(std::move(sprite));
  }
  if (sprites.empty()) {
    throw PerceptionError("no person-shaped foreground found in video '" + path + "'");
  }
  return SpriteLibrary(std::move(sprites));
}

SpriteLibrary detectableSprites(const SpriteLibrary& library, YoloDetector& detector, const RendererParams& params,
                                double distance_m, double min_confidence) {
  RendererParams flat = params;
  flat.position_jitter_cells = 0.0;
  flat.tree_density_per_ha = 0.0;  // the check is of the cut-outs, not of what may stand in front
  flat.lighting_variation = 0.0;
  flat.terrain_amplitude_m = 0.0;
  const CameraRenderer renderer(flat, library);
  const CameraIntrinsics& k = renderer.intrinsics();
  // Several people a frame, side by side `distance_m` ahead, one detector
  // run per frame: lateral spacing of a sixth of the half-width in view.
  const double half_width_m = distance_m * (k.cx / k.fx) * 0.8;
  const int per_frame = 9;
  const double spacing = 2.0 * half_width_m / (per_frame - 1);
  std::vector<PersonSprite> kept;
  for (size_t first = 0; first < library.size(); first += per_frame) {
    std::vector<PersonPlacement> people;
    for (size_t i = first; i < std::min(library.size(), first + per_frame); ++i) {
      people.push_back({{distance_m, -half_width_m + spacing * static_cast<double>(i - first)}, static_cast<int>(i)});
    }
    const RgbdFrame frame = renderer.renderPeople(people, CameraPose2D{});
    const std::vector<Detection> detections = detector.detect(frame.bgr);
    for (const PersonPlacement& p : people) {
      // CameraPose2D{} looks east: map y is to the left, so u falls with y.
      const double u = k.cx - k.fx * p.position_m.y() / p.position_m.x();
      double best = 0.0;
      for (const Detection& d : detections) {
        if (d.box.x <= u && u <= d.box.x + d.box.width) best = std::max(best, d.confidence);
      }
      if (best >= min_confidence) kept.push_back(library.sprites()[static_cast<size_t>(p.sprite)]);
    }
  }
  if (kept.empty()) {
    throw PerceptionError("none of the " + std::to_string(library.size()) + " person cut-outs is detected at " +
                          std::to_string(distance_m) + " m with confidence >= " + std::to_string(min_confidence));
  }
  return SpriteLibrary(std::move(kept));
}

std::string RendererParams::validate() const {
  if (width < 32 || height < 32 || width > 8192 || height > 8192) {
    return "renderer image size must be in [32, 8192] px, got " + std::to_string(width) + "x" +
           std::to_string(height);
  }
  if (!(hfov_deg > 1.0 && hfov_deg < 170.0)) return "renderer hfov_deg must be in (1, 170), got " + std::to_string(hfov_deg);
  if (!(camera_height_m > 0.0 && camera_height_m < 100.0)) return "camera_height_m must be in (0, 100) m";
  if (!(person_height_m > 0.0 && person_height_m < 10.0)) return "person_height_m must be in (0, 10) m";
  if (!(haze_distance_m > 0.0) || !std::isfinite(haze_distance_m)) return "haze_distance_m must be > 0";
  if (!(tree_density_per_ha >= 0.0 && tree_density_per_ha <= kMaxTreeDensityPerHa)) {
    return "tree_density_per_ha must be in [0, 2000] trees per hectare, got " + std::to_string(tree_density_per_ha);
  }
  if (!(scenery_radius_m > 0.0 && scenery_radius_m <= 1000.0)) return "scenery_radius_m must be in (0, 1000] m";
  if (!(lighting_variation >= 0.0 && lighting_variation <= 1.0)) {
    return "lighting_variation must be in [0, 1], got " + std::to_string(lighting_variation);
  }
  // The eye (camera_height_m above ground at most `amplitude` low) must see
  // over every crest (at most `amplitude` high).
  if (!(terrain_amplitude_m >= 0.0 && terrain_amplitude_m <= kMaxTerrainAmplitudeM &&
        2.0 * terrain_amplitude_m < camera_height_m)) {
    return "terrain_amplitude_m must be in [0, " + std::to_string(kMaxTerrainAmplitudeM).substr(0, 3) +
           "] m and below half camera_height_m (the camera sees over every crest), got " +
           std::to_string(terrain_amplitude_m);
  }
  if (!(position_jitter_cells >= 0.0 && position_jitter_cells < 0.5)) {
    return "position_jitter_cells must be in [0, 0.5) so people stay in their cells, got " +
           std::to_string(position_jitter_cells);
  }
  return {};
}

CameraRenderer::CameraRenderer(const RendererParams& params, SpriteLibrary sprites)
    : params_(params), sprites_(std::move(sprites)), terrain_(params.terrain_amplitude_m, params.world_seed) {
  if (const std::string e = params.validate(); !e.empty()) throw PerceptionError(e);
  if (sprites_.size() == 0) throw PerceptionError("renderer: the sprite library is empty");
  intrinsics_ = CameraIntrinsics::fromHorizontalFov(params.width, params.height, params.hfov_deg);
  // Grass: a few long waves (mowing stripes, patches) in world coordinates.
  Rng rng(params.texture_seed);
  const double wavelengths_m[] = {23.0, 9.0, 4.1, 1.7};
  const double amplitudes[] = {0.12, 0.08, 0.06, 0.05};
  for (int i = 0; i < 4; ++i) {
    const double angle = 2.0 * M_PI * rng.uniform();
    const double k = 2.0 * M_PI / wavelengths_m[i];
    grass_waves_.emplace_back(k * std::cos(angle), k * std::sin(angle), 2.0 * M_PI * rng.uniform(), amplitudes[i]);
  }
}

RgbdFrame CameraRenderer::render(const GridGeometry& grid, const std::vector<int>& target_cells,
                                 const CameraPose2D& camera) const {
  std::vector<PersonPlacement> people;
  for (int cell : target_cells) {
    if (!grid.containsIndex(cell)) {
      throw PerceptionError("renderer: target cell " + std::to_string(cell) + " is not in the grid");
    }
    // A fixed place in the cell, the same from every view.
    Rng place(deriveSeed(params_.texture_seed, static_cast<uint64_t>(cell), 0x5eed));
    const double jitter = params_.position_jitter_cells * grid.cell_size_m;
    const Eigen::Vector2d offset((2.0 * place.uniform() - 1.0) * jitter, (2.0 * place.uniform() - 1.0) * jitter);
    people.push_back({grid.cellCenterMeters(cell) + offset, cell});
  }
  RgbdFrame frame = renderPeople(people, camera);
  for (size_t i = 0; i < people.size(); ++i) {
    if (frame.visible_share[i] < 0.5) frame.occluded_cells.push_back(target_cells[i]);
  }
  return frame;
}

RgbdFrame CameraRenderer::renderPeople(const std::vector<PersonPlacement>& people,
                                       const CameraPose2D& camera) const {
  if (params_.tree_density_per_ha <= 0.0) return renderScene(people, {}, camera);
  return renderScene(people, scenery(camera.position_m, params_.scenery_radius_m, people), camera);
}

std::vector<SceneryObject> CameraRenderer::scenery(const Eigen::Vector2d& centre_m, double radius_m,
                                                   const std::vector<PersonPlacement>& people) const {
  std::vector<Eigen::Vector2d> feet;
  for (const PersonPlacement& p : people) feet.push_back(p.position_m);
  return placeScenery(params_.tree_density_per_ha, params_.world_seed, centre_m, radius_m, feet);
}

RgbdFrame CameraRenderer::renderScene(const std::vector<PersonPlacement>& people,
                                      const std::vector<SceneryObject>& scenery, const CameraPose2D& camera) const {
  const CameraIntrinsics& k = intrinsics_;
  RgbdFrame frame;
  frame.intrinsics = k;
  frame.bgr.create(params_.height, params_.width, CV_8UC3);
  frame.depth_m.create(params_.height, params_.width, CV_32FC1);
  const Eigen::Vector2d forward(std::cos(camera.yaw_rad), std::sin(camera.yaw_rad));
  const Eigen::Vector2d right(std::sin(camera.yaw_rad), -std::cos(camera.yaw_rad));
  const cv::Vec3d sky_top(170, 118, 72), sky_horizon(214, 196, 178);  // BGR
  const cv::Vec3d grass(38, 96, 82), haze(200, 190, 180);
  const float infinity = std::numeric_limits<float>::infinity();
  const uint64_t speckle_seed = params_.texture_seed ^ 0x9e3779b97f4a7c15ULL;
  // The camera rides the ground: its optical centre is camera_height_m above
  // the ground under it (level: the mount keeps the optical axis horizontal).
  const double eye_m = terrain_.height(camera.position_m) + params_.camera_height_m;

  // Lighting of this world: sun brightness and tint, and the direction
  // shadows fall (from world_seed, so a world keeps its light).
  Rng light(deriveSeed(params_.world_seed, 0x119b7));
  const double brightness = 1.0 + params_.lighting_variation * 0.2 * (2.0 * light.uniform() - 1.0);
  cv::Vec3d gain;
  for (int c = 0; c < 3; ++c) gain[c] = brightness * (1.0 + params_.lighting_variation * 0.06 * (2.0 * light.uniform() - 1.0));
  const double sun_azimuth = 2.0 * M_PI * light.uniform();
  const double shadow_per_height = 0.4 + 0.8 * light.uniform();  // tan of the sun's zenith angle

  // Grass at map point p, z [m] ahead, `sun` the slope's light relative to
  // flat ground.
  auto grassColour = [&](const Eigen::Vector2d& p, double z, double fade, double sun) {
    double shade = 1.0;
    for (const Eigen::Vector4d& w : grass_waves_) shade += w[3] * std::sin(w[0] * p.x() + w[1] * p.y() + w[2]);
    // Tufts of grass: 6 cm noise, averaged away with distance as a real
    // camera's pixels do.
    const double speckle = valueNoise(p.x() / 0.06, p.y() / 0.06, speckle_seed);
    shade += 0.18 * speckle / (1.0 + z / 8.0);
    const cv::Vec3d c = grass * (shade * sun) * (1.0 - fade) + haze * fade;
    return cv::Vec3b(cv::saturate_cast<uint8_t>(c[0]), cv::saturate_cast<uint8_t>(c[1]),
                     cv::saturate_cast<uint8_t>(c[2]));
  };
  auto skyColour = [&](int v) {
    const double t = std::clamp(-(v - k.cy) / k.cy, 0.0, 1.0);
    const cv::Vec3d c = sky_horizon * (1.0 - t) + sky_top * t;
    return cv::Vec3b(cv::saturate_cast<uint8_t>(c[0]), cv::saturate_cast<uint8_t>(c[1]),
                     cv::saturate_cast<uint8_t>(c[2]));
  };

  if (terrain_.flat()) {
    for (int v = 0; v < params_.height; ++v) {
      cv::Vec3b* rgb = frame.bgr.ptr<cv::Vec3b>(v);
      float* depth = frame.depth_m.ptr<float>(v);
      const double below = v - k.cy;  // [px] below the horizon
      if (below < 0.5) {
        const cv::Vec3b c = skyColour(v);
        for (int u = 0; u < params_.width; ++u) {
          rgb[u] = c;
          depth[u] = infinity;
        }
        continue;
      }
      const double z = k.fy * params_.camera_height_m / below;  // planar depth of the ground [m]
      const double fade = 1.0 - std::exp(-z / params_.haze_distance_m);
      for (int u = 0; u < params_.width; ++u) {
        const double lateral = z * (u - k.cx) / k.fx;
        rgb[u] = grassColour(camera.position_m + z * forward + lateral * right, z, fade, 1.0);
        depth[u] = static_cast<float>(z);
      }
    }
  } else {
    // Column by column, where each row's ray first meets the height field
    // (bottom row first), and how the slope there faces the sun: the light
    // relative to flat ground, n . s / cos(zenith) = (1 - grad h . tan(zenith)
    // s_xy) / |(-grad h, 1)| with s_xy the horizontal direction to the sun.
    std::vector<double> drop(static_cast<size_t>(params_.height));
    for (int i = 0; i < params_.height; ++i) drop[static_cast<size_t>(i)] = (params_.height - 1 - i - k.cy) / k.fy;
    const Eigen::Vector2d toward_sun = -shadow_per_height * Eigen::Vector2d(std::cos(sun_azimuth), std::sin(sun_azimuth));
    // Columns as rows, bottom row first, then turned into the image.
    cv::Mat column_depth(params_.width, params_.height, CV_32FC1), column_sun(params_.width, params_.height, CV_32FC1);
    std::vector<GroundHit> hits;
    for (int u = 0; u < params_.width; ++u) {
      intersectColumn(terrain_, camera.position_m, eye_m, forward + ((u - k.cx) / k.fx) * right, drop, &hits);
      float* depth = column_depth.ptr<float>(u);
      float* lit = column_sun.ptr<float>(u);
      for (size_t i = 0; i < hits.size(); ++i) {
        const GroundHit& hit = hits[i];
        depth[i] = static_cast<float>(hit.depth_m);
        lit[i] = static_cast<float>(
            std::max(0.0, (1.0 - hit.gradient.dot(toward_sun)) / std::sqrt(1.0 + hit.gradient.squaredNorm())));
      }
    }
    cv::Mat sun;
    cv::flip(column_depth.t(), frame.depth_m, 0);
    cv::flip(column_sun.t(), sun, 0);
    for (int v = 0; v < params_.height; ++v) {
      cv::Vec3b* rgb = frame.bgr.ptr<cv::Vec3b>(v);
      const float* depth = frame.depth_m.ptr<float>(v);
      const float* lit = sun.ptr<float>(v);
      const cv::Vec3b sky = skyColour(v);
      for (int u = 0; u < params_.width; ++u) {
        const double z = depth[u];
        if (!std::isfinite(z)) {
          rgb[u] = sky;
          continue;
        }
        const Eigen::Vector2d p = camera.position_m + z * (forward + ((u - k.cx) / k.fx) * right);
        rgb[u] = grassColour(p, z, 1.0 - std::exp(-z / params_.haze_distance_m), lit[u]);
      }
    }
  }

  // Scenery in front of the camera, clear of it (it cannot stand in a tree).
  std::vector<SceneryObject> in_view;
  for (const SceneryObject& o : scenery) {
    if (clearOfCamera(o, camera.position_m)) in_view.push_back(o);
  }
  drawShadows(in_view, camera, k, eye_m, terrain_, sun_azimuth, shadow_per_height, &frame);
  for (const SceneryObject& o : in_view) drawObject(o, camera, k, eye_m - terrain_.height(o.position_m), terrain_, &frame);

  struct Visible {
    double z, x;
    int sprite;
    int index;  // into `people`
    double eye_above_feet_m;  // [m] the camera above the ground the person stands on
  };
  std::vector<Visible> visible;
  const int sprite_count = static_cast<int>(sprites_.size());
  for (size_t i = 0; i < people.size(); ++i) {
    const PersonPlacement& person = people[i];
    const Eigen::Vector2d d = person.position_m - camera.position_m;
    const double z = d.dot(forward);
    if (z < 0.3) continue;  // behind or at the camera
    visible.push_back({z, d.dot(right), ((person.sprite % sprite_count) + sprite_count) % sprite_count,
                       static_cast<int>(i), eye_m - terrain_.height(person.position_m)});
  }
  // Which person each pixel's depth belongs to (-1: ground or scenery), for
  // the ground truth of how much of each person is seen.
  cv::Mat owner(params_.height, params_.width, CV_32SC1, cv::Scalar(-1));
  std::vector<int> person_pixels(people.size(), 0);
  // Far to near, so nearer people blend over farther ones.
  std::sort(visible.begin(), visible.end(), [](const Visible& a, const Visible& b) { return a.z > b.z; });
  const cv::Rect image_rect(0, 0, params_.width, params_.height);
  for (const Visible& person : visible) {
    const PersonSprite& sprite = sprites_.sprites()[static_cast<size_t>(person.sprite)];
    const double height_px = k.fy * params_.person_height_m / person.z;
    const double width_px = height_px * sprite.bgr.cols / sprite.bgr.rows;
    if (height_px < 2.0 || width_px < 1.0) continue;
    const double u_centre = k.cx + k.fx * person.x / person.z;
    const double v_feet = k.cy + k.fy * person.eye_above_feet_m / person.z;
    const cv::Rect target(static_cast<int>(std::lround(u_centre - 0.5 * width_px)),
                          static_cast<int>(std::lround(v_feet - height_px)),
                          std::max(1, static_cast<int>(std::lround(width_px))),
                          std::max(1, static_cast<int>(std::lround(height_px))));
    const cv::Rect clipped = target & image_rect;
    if (clipped.empty() || target.width > 4 * params_.width) continue;
    const int interpolation = target.height < sprite.bgr.rows ? cv::INTER_AREA : cv::INTER_LINEAR;
    cv::Mat scaled_bgr, scaled_alpha;
    cv::resize(sprite.bgr, scaled_bgr, target.size(), 0, 0, interpolation);
    cv::resize(sprite.alpha, scaled_alpha, target.size(), 0, 0, interpolation);
    const float z = static_cast<float>(person.z);
    for (int v = clipped.y; v < clipped.y + clipped.height; ++v) {
      cv::Vec3b* rgb = frame.bgr.ptr<cv::Vec3b>(v);
      float* depth = frame.depth_m.ptr<float>(v);
      int* who = owner.ptr<int>(v);
      const cv::Vec3b* src = scaled_bgr.ptr<cv::Vec3b>(v - target.y);
      const float* alpha = scaled_alpha.ptr<float>(v - target.y);
      for (int u = clipped.x; u < clipped.x + clipped.width; ++u) {
        const float a = alpha[u - target.x];
        person_pixels[static_cast<size_t>(person.index)] += a >= 0.5f;
        if (a < 0.02f || !(z < depth[u])) continue;
        const cv::Vec3b s = src[u - target.x];
        for (int c = 0; c < 3; ++c) {
          rgb[u][c] = cv::saturate_cast<uint8_t>(a * s[c] + (1.0f - a) * rgb[u][c]);
        }
        if (a >= 0.5f) {
          depth[u] = z;
          who[u] = person.index;
        }
      }
    }
  }
  std::vector<int> seen(people.size(), 0);
  for (int v = 0; v < owner.rows; ++v) {
    const int* who = owner.ptr<int>(v);
    for (int u = 0; u < owner.cols; ++u) {
      if (who[u] >= 0) ++seen[static_cast<size_t>(who[u])];
    }
  }
  frame.visible_share.assign(people.size(), 0.0);
  for (size_t i = 0; i < people.size(); ++i) {
    if (person_pixels[i] > 0) frame.visible_share[i] = static_cast<double>(seen[i]) / person_pixels[i];
  }
  if (params_.lighting_variation > 0.0) {
    frame.bgr.forEach<cv::Vec3b>([&gain](cv::Vec3b& p, const int*) {
      for (int c = 0; c < 3; ++c) p[c] = cv::saturate_cast<uint8_t>(p[c] * gain[c]);
    });
  }
  return frame;
}

}  // namespace unik::perception
