#pragma once
// A camera renderer for the simulated world: for a robot's pose it draws an
// RGB-D pair of a grass field (flat, or gently undulating) under a sky with
// the targets as people standing at their cells' centres, perspective-scaled
// and occluded by depth.
// The people are real pedestrians cut out of a video at run time, so the real
// detector runs on them; far people come out small, and the detector's
// confidence falls with distance as on real images.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "unik_search/core/grid.hpp"
#include "unik_search/core/scenery.hpp"
#include "unik_search/perception/camera.hpp"
#include "unik_search/perception/detector.hpp"
#include "unik_search/perception/measurement_builder.hpp"
#include "unik_search/perception/terrain.hpp"

namespace unik::perception {

// One person cut out of an image; the feet touch the bottom row.
struct PersonSprite {
  cv::Mat bgr;    // CV_8UC3
  cv::Mat alpha;  // CV_32FC1 in [0, 1], same size: 1 on the person
  std::string source;  // e.g. "vtest.avi frame 120"
};

struct SpriteExtractionParams {
  int background_frames = 60;      // frames whose per-pixel median is the empty scene
  int difference_threshold = 30;   // [grey levels] foreground when any channel differs more
  int min_height_px = 60;          // a person's cut-out height range [px]
  int max_height_px = 160;
  double min_aspect = 1.8;         // height / width range of one standing person
  double max_aspect = 4.5;
  double min_fill = 0.35;          // share of the box the person covers
  int frame_step = 15;             // frames between candidates (different poses)
  int max_sprites = 24;
  std::string validate() const;
};

class SpriteLibrary {
 public:
  // Pedestrians from a video with a static camera (OpenCV's vtest.avi):
  // background by a per-pixel median, foreground blobs kept when shaped as
  // one standing person clear of the frame border. A gzip-compressed video
  // (name ending .gz) is decompressed to a temporary file first. Throws
  // PerceptionError when the video cannot be read or holds no usable person.
  static SpriteLibrary fromVideo(const std::string& path, const SpriteExtractionParams& params = {});
  // Where Debian's opencv-doc puts vtest.avi (plain or .gz); empty when absent.
  static std::string findDefaultVideo();

  explicit SpriteLibrary(std::vector<PersonSprite> sprites);
  const std::vector<PersonSprite>& sprites() const { return sprites_; }
  size_t size() const { return sprites_.size(); }

 private:
  std::vector<PersonSprite> sprites_;
};

struct RendererParams;

// The sprites a detector sees as a person (confidence >= min_confidence)
// when rendered distance_m ahead (nine side by side a frame): drops cut-outs
// that are not one whole person (two people merged, a sign, a torso). Throws
// PerceptionError when none is left.
SpriteLibrary detectableSprites(const SpriteLibrary& library, YoloDetector& detector, const RendererParams& params,
                                double distance_m, double min_confidence);

struct RendererParams {
  int width = 1280;                // [px]
  int height = 720;                // [px]
  double hfov_deg = 90.0;          // [deg] horizontal field of view (AirSim's default)
  double camera_height_m = kDefaultMountHeightM;  // [m] optical centre above the ground (1.8)
  double person_height_m = kPersonHeightM;        // [m] (1.75)
  double haze_distance_m = 600.0;  // [m] distance at which the ground fades 63% into haze
  // [cell sizes] people stand up to this far (along x and y) from their
  // cell's centre, at a fixed place per cell: a real target is anywhere in
  // its cell, and a small far person's detection depends on its exact pixel
  // position (YOLOv3-tiny misses a 25 px person at the image centre that it
  // finds 4 px to either side), which fixed cell centres would alias.
  double position_jitter_cells = 0.3;
  uint64_t texture_seed = 7;       // grass texture
  // Scenery (0: the bare lawn of the first calibration). Trees, and as many
  // bushes, half as many rocks and a tenth as many posts, placed by
  // world_seed over the whole plane (unik::placeScenery: Poisson per 20 m
  // square), never within 1 m of a person or 3 m of the camera. They occlude in colour and depth;
  // each tree casts a shadow on the grass.
  double tree_density_per_ha = 0.0;  // [trees per hectare]
  uint64_t world_seed = 1;           // scenery and lighting
  double scenery_radius_m = 120.0;   // [m] scenery is drawn this far from the camera
  // Sun brightness and tint drawn from world_seed: 0 = fixed light, 1 =
  // brightness 0.8-1.2 and +-6 % per colour channel.
  double lighting_variation = 0.0;
  // [m] gentle undulation of the ground (TerrainHeightField of world_seed,
  // wavelengths 20-80 m): heights within +-amplitude; people, scenery and
  // the camera stand on the local ground. 0: the flat lawn, as before.
  double terrain_amplitude_m = 0.0;
  std::string validate() const;
};

// The scenery is unik_core's (unik_sim's line of sight runs through the same
// objects); the renderer draws its parts (sceneryParts).
using unik::SceneryObject;

struct RgbdFrame {
  cv::Mat bgr;      // CV_8UC3
  cv::Mat depth_m;  // CV_32FC1 planar depth [m]; +inf where the sky is (no return)
  CameraIntrinsics intrinsics;
  // Ground truth per person given to the renderer (same order): the share
  // of its pixels in the image that nothing nearer hides, in [0, 1]; 0 also
  // for a person behind the camera or out of the image.
  std::vector<double> visible_share;
  // The render() call's target cells whose person is less than half visible.
  std::vector<int> occluded_cells;
};

struct PersonPlacement {
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();  // [m] map frame, the feet
  int sprite = 0;  // index into the library (taken modulo its size)
};

class CameraRenderer {
 public:
  // Throws PerceptionError on invalid params or an empty library.
  CameraRenderer(const RendererParams& params, SpriteLibrary sprites);

  // People in `target_cells` (within position_jitter_cells of the centres),
  // each cell always showing the same person at the same place.
  RgbdFrame render(const GridGeometry& grid, const std::vector<int>& target_cells,
                   const CameraPose2D& camera) const;
  RgbdFrame renderPeople(const std::vector<PersonPlacement>& people, const CameraPose2D& camera) const;
  // The same with the given scenery instead of the seeded one.
  RgbdFrame renderScene(const std::vector<PersonPlacement>& people, const std::vector<SceneryObject>& scenery,
                        const CameraPose2D& camera) const;
  // The seeded scenery within `radius_m` of `centre_m`, clear of `people`:
  // the same objects whatever the camera (a function of world_seed only).
  std::vector<SceneryObject> scenery(const Eigen::Vector2d& centre_m, double radius_m,
                                     const std::vector<PersonPlacement>& people) const;

  const RendererParams& params() const { return params_; }
  const CameraIntrinsics& intrinsics() const { return intrinsics_; }
  const SpriteLibrary& sprites() const { return sprites_; }
  const TerrainHeightField& terrain() const { return terrain_; }

 private:
  RendererParams params_;
  SpriteLibrary sprites_;
  TerrainHeightField terrain_;
  CameraIntrinsics intrinsics_;
  std::vector<Eigen::Vector4d> grass_waves_;  // direction x, y [1/m], phase, amplitude
};

}  // namespace unik::perception
