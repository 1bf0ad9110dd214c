#pragma once
// The ground-truth noise models of the paper (Section II): detection noise
// (eq. 1) and location noise (eq. 2).
#include <string>

namespace unik {

// sigma^2(l) = coefficient * l^exponent, l the range in cells (eq. 1). The
// default 0.005 * l^2 is the value of the NATS reference code.
struct DetectionNoiseModel {
  double coefficient = 0.005;  // [1/cells^exponent]
  double exponent = 2.0;
  double variance(double range_cells) const;
  std::string validate() const;
};

// Perceived range = true range + N(0, radial_sigma^2) along the line of sight.
struct LocationNoiseModel {
  double radial_sigma_cells = 1.0;  // r_u [cells]
  std::string validate() const;
};

}  // namespace unik
