#pragma once
// The simulated world's scenery and what it hides, shared by unik_sim (line
// of sight, SimulatedSensor) and the renderer (which draws the same objects):
// trees, and as many bushes, half as many rocks and a tenth as many posts,
// placed by the world's seed over the whole plane, standing on the terrain.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "unik_search/core/grid.hpp"
#include "unik_search/core/terrain.hpp"

namespace unik {

// [m] the camera's optical centre above the ground under it: the camera
// world's mount (config/world/camera.yaml camera/z, the renderer's default).
constexpr double kDefaultMountHeightM = 1.8;
// [m] a standing person, the renderer's people and the line of sight's column.
constexpr double kPersonHeightM = 1.75;
// [m] no object stands within this (plus its radius) of a person.
constexpr double kSceneryPersonClearanceM = 1.0;
// [m] nor within this (plus its radius and crown radius) of the camera: it cannot stand in a tree.
constexpr double kSceneryCameraClearanceM = 3.0;
// [trees per hectare] the largest density placeScenery accepts.
constexpr double kMaxTreeDensityPerHa = 2000.0;

// One object of the scenery, standing on the ground at `position_m`.
struct SceneryObject {
  enum class Kind { kTree, kBush, kRock, kPost };
  Kind kind = Kind::kTree;
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();  // [m] map frame, centre of the base
  double radius_m = 0.3;        // [m] trunk, bush, rock or post radius
  double height_m = 3.0;        // [m] trunk or post height; bush or rock height
  double crown_radius_m = 0.0;  // [m] tree crown (horizontal semi-axis); 0 otherwise
  double crown_height_m = 0.0;  // [m] crown vertical semi-axis
  // Appearance, for the renderer: BGR in [0, 255] of the trunk, bush, rock
  // or post, and of a tree's crown; the seed of leaf gaps and bark.
  Eigen::Vector3d colour = Eigen::Vector3d::Zero();
  Eigen::Vector3d crown_colour = Eigen::Vector3d::Zero();
  uint64_t texture_seed = 0;
};
const char* toString(SceneryObject::Kind kind);

// One solid part of an object: a vertical cylinder (trunk, post) or an
// ellipsoid of revolution (crown, bush, rock). Heights are above the ground
// at the object's base [m].
struct SceneryPart {
  enum class Shape { kCylinder, kEllipsoid };
  Shape shape = Shape::kCylinder;
  double radius_m = 0.0;       // cylinder radius, or the ellipsoid's horizontal semi-axis
  double bottom_m = 0.0;       // cylinder: from this height
  double top_m = 0.0;          // cylinder: to this height
  double centre_m = 0.0;       // ellipsoid: centre height
  double half_height_m = 0.0;  // ellipsoid: vertical semi-axis
  // Nothing of the part below this height: the ground at the base, lower on
  // a slope (-radius |grad h|), where the object reaches down to the ground.
  double floor_m = 0.0;
  // Appearance: holes between leaves in [0, 1] (the renderer's alone; the
  // line of sight treats every part as solid) and the part's BGR colour.
  double leaf_gaps = 0.0;
  Eigen::Vector3d colour = Eigen::Vector3d::Zero();
};
// The parts of an object on `terrain`, in drawing order (a tree's trunk,
// then its crown).
std::vector<SceneryPart> sceneryParts(const SceneryObject& object, const TerrainHeightField& terrain);

// The seeded scenery within `radius_m` of `centre_m`: each 20 m square of the
// plane draws its own objects (Poisson counts) from its own stream of
// world_seed, so the same objects whatever the centre; none within
// kSceneryPersonClearanceM (plus its radius) of a point of `people_m`.
// tree_density_per_ha in [0, kMaxTreeDensityPerHa]; 0: none.
std::vector<SceneryObject> placeScenery(double tree_density_per_ha, uint64_t world_seed,
                                        const Eigen::Vector2d& centre_m, double radius_m,
                                        const std::vector<Eigen::Vector2d>& people_m);
// Whether an object stands far enough from a camera at `camera_m` to be
// drawn or to hide anything (kSceneryCameraClearanceM).
bool clearOfCamera(const SceneryObject& object, const Eigen::Vector2d& camera_m);

// How a cell's person-height column is sampled: a `person_width_m` wide,
// kPersonHeightM high rectangle across the line of sight, `across` x `up`
// points at the centres of equal tiles.
struct ColumnSampling {
  double mount_height_m = kDefaultMountHeightM;  // [m] the camera above its ground
  double person_height_m = kPersonHeightM;       // [m]
  double person_width_m = 0.5;                   // [m]
  int across = 5;
  int up = 8;
  // Empty when valid, else names the bad field.
  std::string validate() const;
};

// What hides the world from a camera: the terrain and the scenery's solid
// parts (leaf gaps are not modelled: a crown or a bush hides all behind it).
class Occluders {
 public:
  Occluders(TerrainHeightField terrain, std::vector<SceneryObject> objects, ColumnSampling sampling = {});

  // Whether the straight segment between two map points [m] (x, y, height)
  // runs above the ground and through no object; the ground is sampled
  // every metre (the shortest wavelength is 20 m). `from_m` is a camera:
  // objects not clearOfCamera of it are not there (the renderer leaves them
  // out too).
  bool lineOfSight(const Eigen::Vector3d& from_m, const Eigen::Vector3d& to_m) const;
  // The share in [0, 1] of the person-height column standing on the ground
  // at `foot_m` that a camera at `camera_m` (mount height above its ground)
  // sees: the share of the column's sample points in line of sight, the
  // ground's crests taken on the column's centre line.
  double columnVisibility(const Eigen::Vector2d& camera_m, const Eigen::Vector2d& foot_m) const;

  const TerrainHeightField& terrain() const { return terrain_; }
  const std::vector<SceneryObject>& objects() const { return objects_; }
  const ColumnSampling& sampling() const { return sampling_; }

 private:
  struct Solid {
    SceneryPart::Shape shape;
    Eigen::Vector2d centre_m;
    double radius_m;
    double z0_m, z1_m;  // cylinder: bottom and top [m] map heights; ellipsoid: centre and vertical semi-axis
    double floor_m;     // [m] map height below which the part is not
    int object;         // index into objects_
  };
  bool blockedBySolid(const Solid& s, const Eigen::Vector3d& from_m, const Eigen::Vector3d& to_m) const;
  // [m] the lowest height at `foot_m` seen over the ground from `eye_m`.
  double lowestSeenHeight(const Eigen::Vector3d& eye_m, const Eigen::Vector2d& foot_m) const;
  // Solids whose planar reach comes within `margin_m` of the planar segment a-b.
  void candidates(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double margin_m,
                  std::vector<int>* solids) const;

  TerrainHeightField terrain_;
  std::vector<SceneryObject> objects_;
  ColumnSampling sampling_;
  std::vector<Solid> solids_;
  // Solids binned on a square lattice by their centre (the search widens by
  // the largest reach).
  double bin_m_ = 10.0;
  Eigen::Vector2d origin_m_ = Eigen::Vector2d::Zero();
  int bins_x_ = 0, bins_y_ = 0;
  double max_reach_m_ = 0.0;
  std::vector<std::vector<int>> bins_;
};

// The scenery and terrain of a search grid for unik_sim: terrain of
// `terrain_amplitude_m` and scenery of `tree_density_per_ha`, both of
// `world_seed`, over the grid (and as far beyond as an object can reach in),
// none within the clearance of a target cell's centre (where its person
// stands). Throws std::invalid_argument on a density or amplitude out of
// range (ColumnSampling's mount must clear twice the amplitude, as the renderer's).
std::shared_ptr<const Occluders> gridOccluders(const GridGeometry& grid, const std::vector<int>& target_cells,
                                               double tree_density_per_ha, double terrain_amplitude_m,
                                               uint64_t world_seed, const ColumnSampling& sampling = {});

}  // namespace unik
