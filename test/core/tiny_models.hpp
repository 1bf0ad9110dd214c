#pragma once
// The model of the hand-worked tiny cases (test_exact_posterior.cpp,
// test_declaration.cpp): sigma^2(l) = 0.04 l^2 on targets, 0.01 l^2 on
// empty cells, prior 0.1 per cell.
#include "unik_search/core/exact_posterior.hpp"
#include "unik_search/core/occupancy.hpp"

namespace unik::test {

inline OccupancyParams tinyModel(double r_u, double report_threshold = 0.0) {
  OccupancyParams model;
  model.prior_probability = 0.1;
  model.target_detection = {0.04, 2.0};
  model.empty_detection = {0.01, 2.0};
  model.location.radial_sigma_cells = r_u;
  model.report_threshold = report_threshold;
  return model;
}

inline ExactPosteriorParams exactParams(int max_targets, DetectionNoiseShape shape) {
  ExactPosteriorParams p;
  p.max_targets = max_targets;
  p.noise_shape = shape;
  return p;
}

}  // namespace unik::test
