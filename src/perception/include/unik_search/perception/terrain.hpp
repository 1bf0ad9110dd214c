#pragma once
// The rendered world's ground: unik_core's TerrainHeightField (the world
// unik_sim's line of sight runs over too), and where the renderer's image
// columns meet it.
#include <vector>

#include <Eigen/Core>

#include "unik_search/core/terrain.hpp"

namespace unik::perception {

using unik::kMaxTerrainAmplitudeM;
using unik::TerrainHeightField;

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
