#pragma once
// The rendered world's ground: a smooth height field drawn from the world's
// seed, a sum of long sine waves (wavelengths 20-80 m in seeded directions),
// so it is the same wherever a camera stands and is never above or below the
// amplitude.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "unik_search/core/terrain_limits.hpp"

namespace unik::perception {

using unik::kMaxTerrainAmplitudeM;

class TerrainHeightField {
 public:
  // amplitude_m >= 0 [m]; 0 is the flat plane z = 0.
  TerrainHeightField(double amplitude_m, uint64_t world_seed);

  // Ground height [m] at a map point, in [-amplitude, amplitude].
  double height(const Eigen::Vector2d& p_m) const;
  // d height / d x and d height / d y at a map point [m/m].
  Eigen::Vector2d gradient(const Eigen::Vector2d& p_m) const;
  double amplitude() const { return amplitude_m_; }
  bool flat() const { return amplitude_m_ == 0.0; }

  // One wave: h += weight * sin(k . p + phase); the weights sum to the
  // amplitude.
  struct Wave {
    Eigen::Vector2d k = Eigen::Vector2d::Zero();  // [rad/m] wave vector
    double phase = 0.0;                           // [rad]
    double weight = 0.0;                          // [m]
  };
  const std::vector<Wave>& waves() const { return waves_; }

  static constexpr double kMinWavelengthM = 20.0;
  static constexpr double kMaxWavelengthM = 80.0;

 private:
  double amplitude_m_;
  std::vector<Wave> waves_;
};

// Where one image column's rays meet the ground. The column's rays leave the
// optical centre at height `eye_height_m` [m] (map frame) along
// `direction` per metre of planar depth (its forward component is 1:
// forward + (u - cx) / fx * right); row v's ray drops `drop[v]` = (v - cy) / fy
// metres per metre of depth. Writes the planar depth [m] where each row's ray
// first meets the ground (+inf where it never does: at or above the
// horizon) and the height field's gradient there (for shading). `drop` must
// fall from first to last (bottom row first). The march samples the height
// field every 1 % of the depth and interpolates linearly between samples:
// the depth is within the pixel's footprint of the analytic intersection
// (within 0.1 % of it on 99 % of ground pixels nearer than 150 m,
// test_terrain.cpp); the eye must be above every crest.
struct GroundHit {
  double depth_m = 0.0;                                // [m] planar
  Eigen::Vector2d gradient = Eigen::Vector2d::Zero();  // [m/m]
};
void intersectColumn(const TerrainHeightField& terrain, const Eigen::Vector2d& origin_m, double eye_height_m,
                     const Eigen::Vector2d& direction, const std::vector<double>& drop, std::vector<GroundHit>* hits);

}  // namespace unik::perception
