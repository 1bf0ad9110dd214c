#include "unik_search/core/noise.hpp"

#include <cmath>

namespace unik {

double DetectionNoiseModel::variance(double range_cells) const {
  // l^2 (the default) is exact either way; skip pow() on hot paths.
  if (exponent == 2.0) return coefficient * (range_cells * range_cells);
  return coefficient * std::pow(range_cells, exponent);
}

std::string DetectionNoiseModel::validate() const {
  if (!(coefficient > 0.0) || !std::isfinite(coefficient)) {
    return "detection noise coefficient must be > 0, got " + std::to_string(coefficient);
  }
  if (!(exponent >= 0.0) || !std::isfinite(exponent)) {
    return "detection noise exponent must be >= 0, got " + std::to_string(exponent);
  }
  return {};
}

std::string LocationNoiseModel::validate() const {
  if (!(radial_sigma_cells >= 0.0) || !std::isfinite(radial_sigma_cells)) {
    return "location noise r_u must be >= 0 cells, got " + std::to_string(radial_sigma_cells);
  }
  return {};
}

}  // namespace unik
