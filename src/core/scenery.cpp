#include "unik_search/core/scenery.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "unik_search/core/rng.hpp"

namespace unik {
namespace {

constexpr double kScenerySquareM = 20.0;  // [m] squares of the plane that draw their own scenery
constexpr double kGroundStepM = 1.0;      // [m] line of sight: the ground sampled this often

int poisson(double mean, Rng* rng) {
  // Knuth's product of uniforms (means up to ~100 here).
  const double limit = std::exp(-mean);
  int k = 0;
  for (double p = rng->uniform(); p > limit; p *= rng->uniform()) ++k;
  return k;
}

double between(Rng* rng, double lo, double hi) { return lo + (hi - lo) * rng->uniform(); }

// The draws of one object, in the order the renderer has always made them
// (a colour's last channel first).
SceneryObject randomObject(SceneryObject::Kind kind, Rng* rng) {
  SceneryObject o;
  o.kind = kind;
  switch (kind) {
    case SceneryObject::Kind::kTree: {
      o.radius_m = between(rng, 0.12, 0.35);
      o.height_m = between(rng, 1.8, 4.3);
      o.crown_radius_m = between(rng, 1.2, 3.0);
      o.crown_height_m = o.crown_radius_m * between(rng, 0.8, 1.4);
      o.colour = Eigen::Vector3d(45, 62, 88) * between(rng, 0.7, 1.25);
      // Greens from bluish-dark to yellowish (BGR).
      const double red = between(rng, 38, 95), green = between(rng, 78, 130), blue = between(rng, 28, 55);
      o.crown_colour = Eigen::Vector3d(blue, green, red);
      break;
    }
    case SceneryObject::Kind::kBush: {
      o.radius_m = between(rng, 0.4, 1.2);
      o.height_m = between(rng, 0.5, 1.3);
      const double red = between(rng, 35, 70), green = between(rng, 70, 115), blue = between(rng, 28, 50);
      o.crown_colour = Eigen::Vector3d(blue, green, red);
      break;
    }
    case SceneryObject::Kind::kRock: {
      o.radius_m = between(rng, 0.2, 0.6);
      o.height_m = between(rng, 0.15, 0.5);
      const double g = between(rng, 95, 155);
      o.colour = Eigen::Vector3d(g, 0.98 * g, 0.94 * g);
      break;
    }
    case SceneryObject::Kind::kPost:
      o.radius_m = between(rng, 0.05, 0.08);
      o.height_m = between(rng, 1.0, 1.6);
      o.colour = Eigen::Vector3d(70, 95, 115) * between(rng, 0.7, 1.2);
      break;
  }
  o.texture_seed = rng->next();
  return o;
}

SceneryPart cylinder(double radius_m, double bottom_m, double top_m, const Eigen::Vector3d& colour) {
  SceneryPart p;
  p.shape = SceneryPart::Shape::kCylinder;
  p.radius_m = radius_m;
  p.bottom_m = bottom_m;
  p.top_m = top_m;
  p.floor_m = bottom_m;
  p.colour = colour;
  return p;
}

SceneryPart ellipsoid(double centre_m, double radius_m, double half_height_m, double floor_m, double leaf_gaps,
                      const Eigen::Vector3d& colour) {
  SceneryPart p;
  p.shape = SceneryPart::Shape::kEllipsoid;
  p.radius_m = radius_m;
  p.centre_m = centre_m;
  p.half_height_m = half_height_m;
  p.floor_m = floor_m;
  p.leaf_gaps = leaf_gaps;
  p.colour = colour;
  return p;
}

// The parameter interval [t0, t1] within [0, 1] where a + t b + t^2 c... :
// the roots of A t^2 + B t + C <= 0 clipped to [0, 1]; false when empty.
bool insideInterval(double a, double b, double c, double* t0, double* t1) {
  if (a <= 0.0) {  // no planar motion: inside everywhere or nowhere
    if (c > 0.0) return false;
    *t0 = 0.0;
    *t1 = 1.0;
    return true;
  }
  const double disc = b * b - 4.0 * a * c;
  if (disc < 0.0) return false;
  const double root = std::sqrt(disc);
  *t0 = std::max(0.0, (-b - root) / (2.0 * a));
  *t1 = std::min(1.0, (-b + root) / (2.0 * a));
  return *t0 <= *t1;
}

}  // namespace

const char* toString(SceneryObject::Kind kind) {
  switch (kind) {
    case SceneryObject::Kind::kTree: return "tree";
    case SceneryObject::Kind::kBush: return "bush";
    case SceneryObject::Kind::kRock: return "rock";
    case SceneryObject::Kind::kPost: return "post";
  }
  return "?";
}

std::vector<SceneryPart> sceneryParts(const SceneryObject& o, const TerrainHeightField& terrain) {
  const double floor_m = 0.0 - o.radius_m * terrain.gradient(o.position_m).norm();  // [m] 0 on flat ground
  switch (o.kind) {
    case SceneryObject::Kind::kTree:
      return {cylinder(o.radius_m, floor_m, o.height_m + 0.3 * o.crown_height_m, o.colour),
              ellipsoid(o.height_m + 0.6 * o.crown_height_m, o.crown_radius_m, o.crown_height_m, floor_m, 0.6,
                        o.crown_colour)};
    case SceneryObject::Kind::kBush:
      return {ellipsoid(0.5 * o.height_m, o.radius_m, 0.5 * o.height_m, floor_m, 0.3, o.crown_colour)};
    case SceneryObject::Kind::kRock:
      return {ellipsoid(0.0, o.radius_m, o.height_m, floor_m, 0.0, o.colour)};
    case SceneryObject::Kind::kPost:
      return {cylinder(o.radius_m, floor_m, o.height_m, o.colour)};
  }
  return {};
}

std::vector<SceneryObject> placeScenery(double tree_density_per_ha, uint64_t world_seed,
                                        const Eigen::Vector2d& centre_m, double radius_m,
                                        const std::vector<Eigen::Vector2d>& people_m) {
  std::vector<SceneryObject> objects;
  const double density = tree_density_per_ha;
  if (density <= 0.0) return objects;
  const double square_m = kScenerySquareM;
  const double trees_per_square = density * square_m * square_m / 1e4;
  const int64_t x0 = static_cast<int64_t>(std::floor((centre_m.x() - radius_m) / square_m));
  const int64_t x1 = static_cast<int64_t>(std::floor((centre_m.x() + radius_m) / square_m));
  const int64_t y0 = static_cast<int64_t>(std::floor((centre_m.y() - radius_m) / square_m));
  const int64_t y1 = static_cast<int64_t>(std::floor((centre_m.y() + radius_m) / square_m));
  for (int64_t ix = x0; ix <= x1; ++ix) {
    for (int64_t iy = y0; iy <= y1; ++iy) {
      // Each square's objects from its own stream: the same whichever
      // camera asks.
      Rng rng(deriveSeed(world_seed, static_cast<uint64_t>(ix), static_cast<uint64_t>(iy), 0x7ee5));
      const struct {
        SceneryObject::Kind kind;
        double mean;
      } kinds[] = {{SceneryObject::Kind::kTree, trees_per_square},
                   {SceneryObject::Kind::kBush, trees_per_square},
                   {SceneryObject::Kind::kRock, 0.5 * trees_per_square},
                   {SceneryObject::Kind::kPost, 0.1 * trees_per_square}};
      for (const auto& k : kinds) {
        const int count = poisson(k.mean, &rng);
        for (int n = 0; n < count; ++n) {
          SceneryObject o = randomObject(k.kind, &rng);
          const double y_draw = rng.uniform(), x_draw = rng.uniform();  // the renderer's order
          o.position_m = Eigen::Vector2d((static_cast<double>(ix) + x_draw) * square_m,
                                         (static_cast<double>(iy) + y_draw) * square_m);
          if ((o.position_m - centre_m).norm() > radius_m) continue;
          const double footprint = std::max(o.radius_m, 0.0);
          const bool on_person = std::any_of(people_m.begin(), people_m.end(), [&](const Eigen::Vector2d& p) {
            return (p - o.position_m).norm() < footprint + kSceneryPersonClearanceM;
          });
          if (!on_person) objects.push_back(o);
        }
      }
    }
  }
  return objects;
}

bool clearOfCamera(const SceneryObject& o, const Eigen::Vector2d& camera_m) {
  return !((o.position_m - camera_m).norm() < kSceneryCameraClearanceM + o.radius_m + o.crown_radius_m);
}

std::string ColumnSampling::validate() const {
  if (!(mount_height_m > 0.0 && mount_height_m < 100.0)) return "mount height must be in (0, 100) m";
  if (!(person_height_m > 0.0 && person_height_m < 10.0)) return "person height must be in (0, 10) m";
  if (!(person_width_m >= 0.0 && person_width_m < 10.0)) return "person width must be in [0, 10) m";
  if (across < 1 || up < 1 || across > 100 || up > 100) return "column samples must be in [1, 100] across and up";
  return {};
}

Occluders::Occluders(TerrainHeightField terrain, std::vector<SceneryObject> objects, ColumnSampling sampling)
    : terrain_(std::move(terrain)), objects_(std::move(objects)), sampling_(sampling) {
  if (const std::string e = sampling_.validate(); !e.empty()) throw std::invalid_argument("column sampling: " + e);
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  for (size_t i = 0; i < objects_.size(); ++i) {
    const SceneryObject& o = objects_[i];
    const double base = terrain_.height(o.position_m);
    for (const SceneryPart& p : sceneryParts(o, terrain_)) {
      const bool empty = p.shape == SceneryPart::Shape::kCylinder ? !(p.top_m > p.bottom_m) : !(p.half_height_m > 0.0);
      if (!(p.radius_m > 0.0) || empty) continue;  // a tree without a crown
      Solid s{p.shape, o.position_m, p.radius_m, 0.0, 0.0, base + p.floor_m, static_cast<int>(i)};
      if (p.shape == SceneryPart::Shape::kCylinder) {
        s.z0_m = base + p.bottom_m;
        s.z1_m = base + p.top_m;
      } else {
        s.z0_m = base + p.centre_m;
        s.z1_m = p.half_height_m;
      }
      solids_.push_back(s);
      max_reach_m_ = std::max(max_reach_m_, p.radius_m);
    }
    lo = lo.cwiseMin(o.position_m);
    hi = hi.cwiseMax(o.position_m);
  }
  if (solids_.empty()) return;
  origin_m_ = lo;
  bins_x_ = static_cast<int>(std::floor((hi.x() - lo.x()) / bin_m_)) + 1;
  bins_y_ = static_cast<int>(std::floor((hi.y() - lo.y()) / bin_m_)) + 1;
  bins_.assign(static_cast<size_t>(bins_x_) * bins_y_, {});
  for (size_t i = 0; i < solids_.size(); ++i) {
    const Eigen::Vector2d q = (solids_[i].centre_m - origin_m_) / bin_m_;
    const int bx = std::min(bins_x_ - 1, static_cast<int>(q.x())), by = std::min(bins_y_ - 1, static_cast<int>(q.y()));
    bins_[static_cast<size_t>(by) * bins_x_ + bx].push_back(static_cast<int>(i));
  }
}

void Occluders::candidates(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double margin_m,
                           std::vector<int>* solids) const {
  solids->clear();
  if (solids_.empty()) return;
  const double widen = margin_m + max_reach_m_;
  const Eigen::Vector2d lo = (a.cwiseMin(b) - origin_m_).array() - widen;
  const Eigen::Vector2d hi = (a.cwiseMax(b) - origin_m_).array() + widen;
  const int bx0 = std::max(0, static_cast<int>(std::floor(lo.x() / bin_m_)));
  const int by0 = std::max(0, static_cast<int>(std::floor(lo.y() / bin_m_)));
  const int bx1 = std::min(bins_x_ - 1, static_cast<int>(std::floor(hi.x() / bin_m_)));
  const int by1 = std::min(bins_y_ - 1, static_cast<int>(std::floor(hi.y() / bin_m_)));
  const Eigen::Vector2d ab = b - a;
  const double length2 = ab.squaredNorm();
  for (int by = by0; by <= by1; ++by) {
    for (int bx = bx0; bx <= bx1; ++bx) {
      for (int i : bins_[static_cast<size_t>(by) * bins_x_ + bx]) {
        const Solid& s = solids_[static_cast<size_t>(i)];
        const double t = length2 > 0.0 ? std::clamp((s.centre_m - a).dot(ab) / length2, 0.0, 1.0) : 0.0;
        if ((a + t * ab - s.centre_m).norm() <= s.radius_m + margin_m) solids->push_back(i);
      }
    }
  }
}

bool Occluders::blockedBySolid(const Solid& s, const Eigen::Vector3d& from_m, const Eigen::Vector3d& to_m) const {
  const Eigen::Vector3d d = to_m - from_m;
  const Eigen::Vector2d f = from_m.head<2>() - s.centre_m;
  double t0 = 0.0, t1 = 0.0;
  if (s.shape == SceneryPart::Shape::kCylinder) {
    const Eigen::Vector2d dxy = d.head<2>();
    if (!insideInterval(dxy.squaredNorm(), 2.0 * f.dot(dxy), f.squaredNorm() - s.radius_m * s.radius_m, &t0, &t1)) {
      return false;
    }
    const double za = from_m.z() + t0 * d.z(), zb = from_m.z() + t1 * d.z();
    return std::max(za, zb) >= s.z0_m && std::min(za, zb) <= s.z1_m;
  }
  // Ellipsoid: the unit sphere after scaling by the semi-axes.
  const Eigen::Vector3d q0(f.x() / s.radius_m, f.y() / s.radius_m, (from_m.z() - s.z0_m) / s.z1_m);
  const Eigen::Vector3d dq(d.x() / s.radius_m, d.y() / s.radius_m, d.z() / s.z1_m);
  if (!insideInterval(dq.squaredNorm(), 2.0 * q0.dot(dq), q0.squaredNorm() - 1.0, &t0, &t1)) return false;
  return std::max(from_m.z() + t0 * d.z(), from_m.z() + t1 * d.z()) >= s.floor_m;
}

double Occluders::lowestSeenHeight(const Eigen::Vector3d& eye_m, const Eigen::Vector2d& foot_m) const {
  // The ray to height z at the foot is at eye + s (z - eye) a share s of the
  // way; over the ground g(s) for every s exactly when
  // z > eye + (g(s) - eye) / s.
  double lowest = -std::numeric_limits<double>::infinity();
  if (terrain_.flat()) return lowest;  // z = 0 everywhere: eye (1 - 1/s) < 0
  const Eigen::Vector2d start = eye_m.head<2>(), along = foot_m - start;
  const int steps = std::max(1, static_cast<int>(std::ceil(along.norm() / kGroundStepM)));
  for (int i = 1; i < steps; ++i) {
    const double s = static_cast<double>(i) / steps;
    lowest = std::max(lowest, eye_m.z() + (terrain_.height(start + s * along) - eye_m.z()) / s);
  }
  return lowest;
}

bool Occluders::lineOfSight(const Eigen::Vector3d& from_m, const Eigen::Vector3d& to_m) const {
  if (!(to_m.z() > lowestSeenHeight(from_m, to_m.head<2>()))) return false;
  std::vector<int> near;
  candidates(from_m.head<2>(), to_m.head<2>(), 0.0, &near);
  for (int i : near) {
    const Solid& s = solids_[static_cast<size_t>(i)];
    if (!clearOfCamera(objects_[static_cast<size_t>(s.object)], from_m.head<2>())) continue;
    if (blockedBySolid(s, from_m, to_m)) return false;
  }
  return true;
}

double Occluders::columnVisibility(const Eigen::Vector2d& camera_m, const Eigen::Vector2d& foot_m) const {
  const Eigen::Vector2d along = foot_m - camera_m;
  const double distance = along.norm();
  if (!(distance > 0.0)) return 1.0;  // the camera stands on it
  const Eigen::Vector3d eye(camera_m.x(), camera_m.y(), terrain_.height(camera_m) + sampling_.mount_height_m);
  const double ground = terrain_.height(foot_m);
  const double lowest = lowestSeenHeight(eye, foot_m);
  const Eigen::Vector2d across(-along.y() / distance, along.x() / distance);
  std::vector<int> near;
  candidates(camera_m, foot_m, 0.5 * sampling_.person_width_m, &near);
  near.erase(std::remove_if(near.begin(), near.end(),
                            [&](int i) {
                              return !clearOfCamera(objects_[static_cast<size_t>(solids_[static_cast<size_t>(i)].object)],
                                                    camera_m);
                            }),
             near.end());
  int seen = 0;
  for (int a = 0; a < sampling_.across; ++a) {
    const double offset = ((a + 0.5) / sampling_.across - 0.5) * sampling_.person_width_m;
    const Eigen::Vector2d point = foot_m + offset * across;
    for (int u = 0; u < sampling_.up; ++u) {
      const Eigen::Vector3d target(point.x(), point.y(), ground + (u + 0.5) / sampling_.up * sampling_.person_height_m);
      if (!(target.z() > lowest)) continue;
      const bool blocked = std::any_of(near.begin(), near.end(), [&](int i) {
        return blockedBySolid(solids_[static_cast<size_t>(i)], eye, target);
      });
      seen += blocked ? 0 : 1;
    }
  }
  return static_cast<double>(seen) / (sampling_.across * sampling_.up);
}

std::shared_ptr<const Occluders> gridOccluders(const GridGeometry& grid, const std::vector<int>& target_cells,
                                               double tree_density_per_ha, double terrain_amplitude_m,
                                               uint64_t world_seed, const ColumnSampling& sampling) {
  if (!(tree_density_per_ha >= 0.0 && tree_density_per_ha <= kMaxTreeDensityPerHa)) {
    throw std::invalid_argument("tree density must be in [0, " + std::to_string(static_cast<int>(kMaxTreeDensityPerHa)) +
                                "] trees per hectare, got " + std::to_string(tree_density_per_ha));
  }
  if (!(terrain_amplitude_m >= 0.0 && terrain_amplitude_m <= kMaxTerrainAmplitudeM &&
        2.0 * terrain_amplitude_m < sampling.mount_height_m)) {
    throw std::invalid_argument("terrain amplitude must be in [0, " + std::to_string(kMaxTerrainAmplitudeM) +
                                "] m and below half the mount height (the camera sees over every crest), got " +
                                std::to_string(terrain_amplitude_m));
  }
  std::vector<Eigen::Vector2d> people;
  for (int cell : target_cells) people.push_back(grid.cellCenterMeters(cell));
  // Objects reach at most a crown radius (3 m) beyond their centre; one
  // more metre of margin.
  const Eigen::Vector2d size(grid.width * grid.cell_size_m, grid.height * grid.cell_size_m);
  const double reach = 4.0;
  std::vector<SceneryObject> objects;
  for (SceneryObject& o : placeScenery(tree_density_per_ha, world_seed, 0.5 * size, 0.5 * size.norm() + reach, people)) {
    const Eigen::Vector2d p = o.position_m;
    if (p.x() >= -reach && p.y() >= -reach && p.x() <= size.x() + reach && p.y() <= size.y() + reach) {
      objects.push_back(std::move(o));
    }
  }
  return std::make_shared<const Occluders>(TerrainHeightField(terrain_amplitude_m, world_seed), std::move(objects),
                                           sampling);
}

}  // namespace unik
