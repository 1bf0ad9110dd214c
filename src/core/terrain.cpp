#include "unik_search/core/terrain.hpp"

#include <cmath>
#include <utility>

#include "unik_search/core/rng.hpp"

namespace unik {
namespace {

constexpr int kWaveCount = 6;

}  // namespace

TerrainHeightField::TerrainHeightField(double amplitude_m, uint64_t world_seed) : amplitude_m_(amplitude_m) {
  if (!(amplitude_m > 0.0)) return;  // flat: no waves, height exactly 0
  Rng rng(deriveSeed(world_seed, 0x7e55a1));
  std::vector<double> wavelengths;
  double sum = 0.0;
  for (int i = 0; i < kWaveCount; ++i) {
    // Log-uniform wavelengths; longer waves higher (weight ~ wavelength), so
    // each wave adds about the same slope.
    const double wavelength = kMinWavelengthM * std::pow(kMaxWavelengthM / kMinWavelengthM, rng.uniform());
    const double angle = 2.0 * M_PI * rng.uniform();
    const double k = 2.0 * M_PI / wavelength;
    Wave w;
    w.k = Eigen::Vector2d(k * std::cos(angle), k * std::sin(angle));
    w.phase = 2.0 * M_PI * rng.uniform();
    w.weight = wavelength;
    sum += wavelength;
    waves_.push_back(w);
  }
  for (Wave& w : waves_) w.weight *= amplitude_m / sum;
}

TerrainHeightField::TerrainHeightField(std::vector<Wave> waves) : amplitude_m_(0.0), waves_(std::move(waves)) {
  for (const Wave& w : waves_) amplitude_m_ += std::abs(w.weight);
}

double TerrainHeightField::height(const Eigen::Vector2d& p_m) const {
  double h = 0.0;
  for (const Wave& w : waves_) h += w.weight * std::sin(w.k.dot(p_m) + w.phase);
  return h;
}

Eigen::Vector2d TerrainHeightField::gradient(const Eigen::Vector2d& p_m) const {
  Eigen::Vector2d g = Eigen::Vector2d::Zero();
  for (const Wave& w : waves_) g += w.weight * std::cos(w.k.dot(p_m) + w.phase) * w.k;
  return g;
}

}  // namespace unik
