#pragma once
// The simulated world's ground, shared by unik_sim's line of sight and the
// renderer: a smooth height field drawn from the world's seed, a sum of long
// sine waves (wavelengths 20-80 m in seeded directions), so it is the same
// wherever a camera stands and is never above or below the amplitude.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "unik_search/core/terrain_limits.hpp"

namespace unik {

class TerrainHeightField {
 public:
  // amplitude_m >= 0 [m]; 0 is the flat plane z = 0.
  TerrainHeightField(double amplitude_m, uint64_t world_seed);

  // One wave: h += weight * sin(k . p + phase); the weights sum to the
  // amplitude.
  struct Wave {
    Eigen::Vector2d k = Eigen::Vector2d::Zero();  // [rad/m] wave vector
    double phase = 0.0;                           // [rad]
    double weight = 0.0;                          // [m]
  };
  // A height field of the given waves (its amplitude the sum of |weight|):
  // a hand-made ground, e.g. one crest.
  explicit TerrainHeightField(std::vector<Wave> waves);

  // Ground height [m] at a map point, in [-amplitude, amplitude].
  double height(const Eigen::Vector2d& p_m) const;
  // d height / d x and d height / d y at a map point [m/m].
  Eigen::Vector2d gradient(const Eigen::Vector2d& p_m) const;
  double amplitude() const { return amplitude_m_; }
  bool flat() const { return amplitude_m_ == 0.0; }

  const std::vector<Wave>& waves() const { return waves_; }

  static constexpr double kMinWavelengthM = 20.0;
  static constexpr double kMaxWavelengthM = 80.0;

 private:
  double amplitude_m_;
  std::vector<Wave> waves_;
};

}  // namespace unik
