// What the world's occluders hide: line of sight past a trunk and over a
// crest against hand-computed geometry, a person-height column's visible
// share against a brute-force march through the same solids, the simulated
// sensor hiding what is hidden, and unik_sim's occluder flags.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <vector>

#include "test_helpers.hpp"
#include "unik_search/core/experiment.hpp"
#include "unik_search/core/scenery.hpp"
#include "unik_search/core/sensor.hpp"

namespace unik {
namespace {

const TerrainHeightField kFlat(0.0, 1);

SceneryObject post(const Eigen::Vector2d& at, double radius_m, double height_m) {
  SceneryObject o;
  o.kind = SceneryObject::Kind::kPost;
  o.position_m = at;
  o.radius_m = radius_m;
  o.height_m = height_m;
  return o;
}

// Camera at the origin (eye 1.8 m up on flat ground), a trunk 0.3 m in
// radius 10 m ahead, columns 20 m ahead: 5 x 8 sample points, 0.5 m wide.
TEST(LineOfSight, OneTrunkHidesTheColumnBehindItNotBeside) {
  const Occluders tall(kFlat, {post({10.0, 0.0}, 0.3, 3.0)});
  // Straight behind: every ray passes the trunk's axis within 0.125 m (half
  // the column's half width), at heights 0.9-1.8 m: all hidden.
  EXPECT_EQ(tall.columnVisibility({0.0, 0.0}, {20.0, 0.0}), 0.0);
  // 3 m aside: the rays pass 1.5 +- 0.125 m from the axis.
  EXPECT_EQ(tall.columnVisibility({0.0, 0.0}, {20.0, 3.0}), 1.0);
  // 0.65 m aside: a ray through the column point offset o (-0.2, -0.1, 0,
  // 0.1, 0.2 m across) passes 10 (0.65 + o) / 20.01 m from the axis: 0.22 and
  // 0.27 m (hidden) for the two left samples, >= 0.32 m for the others.
  EXPECT_NEAR(tall.columnVisibility({0.0, 0.0}, {20.0, 0.65}), 0.6, 1e-12);
  // A post 1.2 m high straight ahead: the ray to height z crosses it at
  // (1.8 + z) / 2, below 1.2 m for z < 0.6 m: the lowest 3 of the 8 heights
  // (0.11, 0.33, 0.55 m) hidden in every sample column.
  const Occluders low(kFlat, {post({10.0, 0.0}, 0.3, 1.2)});
  EXPECT_NEAR(low.columnVisibility({0.0, 0.0}, {20.0, 0.0}), 1.0 - 3.0 / 8.0, 1e-12);
  // Over the top: to 4.5 m up at 20 m the ray is 3.15 m up at the trunk.
  EXPECT_TRUE(tall.lineOfSight({0.0, 0.0, 1.8}, {20.0, 0.0, 4.5}));
  EXPECT_FALSE(tall.lineOfSight({0.0, 0.0, 1.8}, {20.0, 0.0, 4.0}));  // 2.9 m at the trunk
  // Beyond the trunk's end, or with the trunk behind the target: seen.
  EXPECT_TRUE(tall.lineOfSight({0.0, 0.0, 1.8}, {8.0, 0.0, 1.0}));
  // A trunk within 3 m (plus its radius) of the camera is not there (the
  // camera cannot stand in a tree; the renderer leaves it out too).
  const Occluders at_camera(kFlat, {post({2.0, 0.0}, 0.3, 3.0)});
  EXPECT_EQ(at_camera.columnVisibility({0.0, 0.0}, {20.0, 0.0}), 1.0);
  EXPECT_EQ(at_camera.columnVisibility({-10.0, 0.0}, {20.0, 0.0}), 0.0);  // seen from afar it hides
}

// One crest: ground h(x) = 0.5 sin(2 pi x / 20). The camera stands in the
// trough at x = 15 (eye at -0.5 + 1.8 = 1.3 m), the next trough is at x = 35
// behind the crest at x = 25. A share s of the way the ground is
// g(s) = -0.5 cos(2 pi s); the ray to height z at x = 35 clears it where
// z > 1.3 + (g(s) - 1.3) / s, largest (-0.186 m) near s = 0.59 on the far
// slope: the hollow's lowest 0.31 m are hidden.
TEST(LineOfSight, CrestHidesTheHollowBeyond) {
  TerrainHeightField::Wave wave;
  wave.k = {2.0 * M_PI / 20.0, 0.0};
  wave.weight = 0.5;
  const Occluders hill(TerrainHeightField({wave}), {});
  ASSERT_NEAR(hill.terrain().height({25.0, 0.0}), 0.5, 1e-12);
  ASSERT_NEAR(hill.terrain().height({35.0, 3.0}), -0.5, 1e-12);
  const Eigen::Vector3d eye(15.0, 0.0, 1.3);
  EXPECT_FALSE(hill.lineOfSight(eye, {35.0, 0.0, -0.25}));
  EXPECT_TRUE(hill.lineOfSight(eye, {35.0, 0.0, -0.10}));
  EXPECT_TRUE(hill.lineOfSight(eye, {35.0, 0.0, 1.0}));
  // The crest itself is seen, and the hollow from above it.
  EXPECT_TRUE(hill.lineOfSight(eye, {25.0, 0.0, 0.6}));
  EXPECT_TRUE(hill.lineOfSight({25.0, 0.0, 2.3}, {35.0, 0.0, -0.4}));
  // A column in the hollow: its lowest sample (0.11 m up, at -0.39 m) is
  // hidden, the next (0.33 m up, at -0.17 m) seen, in each of the 5 across.
  EXPECT_NEAR(hill.columnVisibility({15.0, 0.0}, {35.0, 0.0}), 7.0 / 8.0, 1e-12);
  // On flat ground nothing is hidden.
  const Occluders flat(kFlat, {});
  EXPECT_TRUE(flat.lineOfSight({0.0, 0.0, 1.8}, {60.0, 0.0, 0.01}));
  EXPECT_EQ(flat.columnVisibility({0.0, 0.0}, {60.0, 5.0}), 1.0);
}

// The reference: each sample ray marched in 2000 steps, a step hidden when
// it is under the ground or inside a solid part (point membership, no
// intersection algebra); the same sample layout (tile centres).
double marchedVisibility(const Occluders& occ, const Eigen::Vector2d& camera, const Eigen::Vector2d& foot) {
  const TerrainHeightField& terrain = occ.terrain();
  const ColumnSampling& c = occ.sampling();
  const Eigen::Vector3d eye(camera.x(), camera.y(), terrain.height(camera) + c.mount_height_m);
  const Eigen::Vector2d along = (foot - camera).normalized();
  const Eigen::Vector2d across(-along.y(), along.x());
  struct Near {
    SceneryObject object;
    std::vector<SceneryPart> parts;
    double base;
  };
  std::vector<Near> near;
  for (const SceneryObject& o : occ.objects()) {
    if (!clearOfCamera(o, camera)) continue;
    const Eigen::Vector2d d = o.position_m - camera;
    const double t = std::clamp(d.dot(foot - camera) / (foot - camera).squaredNorm(), 0.0, 1.0);
    if ((camera + t * (foot - camera) - o.position_m).norm() > 5.0) continue;  // reach <= 3 m
    near.push_back({o, sceneryParts(o, terrain), terrain.height(o.position_m)});
  }
  auto inside = [&](const Eigen::Vector3d& p) {
    if (p.z() <= terrain.height(p.head<2>())) return true;
    for (const Near& n : near) {
      const double r = (p.head<2>() - n.object.position_m).norm();
      for (const SceneryPart& part : n.parts) {
        const double z = p.z() - n.base;
        if (z < part.floor_m) continue;
        if (part.shape == SceneryPart::Shape::kCylinder) {
          if (r < part.radius_m && z >= part.bottom_m && z <= part.top_m) return true;
        } else if (part.radius_m > 0.0 && part.half_height_m > 0.0) {
          const double q = (r / part.radius_m) * (r / part.radius_m) +
                           ((z - part.centre_m) / part.half_height_m) * ((z - part.centre_m) / part.half_height_m);
          if (q < 1.0) return true;
        }
      }
    }
    return false;
  };
  const double ground = terrain.height(foot);
  int seen = 0;
  for (int a = 0; a < c.across; ++a) {
    const Eigen::Vector2d point = foot + ((a + 0.5) / c.across - 0.5) * c.person_width_m * across;
    for (int u = 0; u < c.up; ++u) {
      const Eigen::Vector3d target(point.x(), point.y(), ground + (u + 0.5) / c.up * c.person_height_m);
      bool hidden = false;
      const int steps = 2000;
      for (int i = 1; i < steps && !hidden; ++i) hidden = inside(eye + (target - eye) * (double(i) / steps));
      seen += hidden ? 0 : 1;
    }
  }
  return static_cast<double>(seen) / (c.across * c.up);
}

// On the renderer's seeded world (150 trees/ha and as many bushes, half as
// many rocks, a tenth as many posts; terrain 0.5 m), columns 1-5 cells from
// cameras at cell centres: the analytic share is the marched one, up to a
// ray that grazes a surface between two march steps.
TEST(Occluders, ColumnVisibilityMatchesABruteForceMarch) {
  const GridGeometry grid{16, 16, 15.0};
  const std::shared_ptr<const Occluders> occ = gridOccluders(grid, {}, 150.0, 0.5, 3);
  ASSERT_GT(occ->objects().size(), 1500u) << "5.8 ha at 150 trees/ha, 2.6 objects per tree";
  Rng rng(11);
  double total_difference = 0.0;
  int partly = 0, hidden = 0;
  const int columns = 60;
  for (int i = 0; i < columns; ++i) {
    const int cx = 2 + static_cast<int>(rng.uniformInt(12)), cy = 2 + static_cast<int>(rng.uniformInt(12));
    const int dx = static_cast<int>(rng.uniformInt(11)) - 5, dy = static_cast<int>(rng.uniformInt(11)) - 5;
    if ((dx == 0 && dy == 0) || !grid.contains(cx + dx, cy + dy)) continue;
    const Eigen::Vector2d camera = grid.cellCenterMeters(grid.index(cx, cy));
    const Eigen::Vector2d foot = grid.cellCenterMeters(grid.index(cx + dx, cy + dy));
    const double analytic = occ->columnVisibility(camera, foot);
    const double marched = marchedVisibility(*occ, camera, foot);
    EXPECT_LE(std::abs(analytic - marched), 2.0 / 40.0 + 1e-12) << "camera " << camera.transpose() << " foot "
                                                                 << foot.transpose();
    total_difference += std::abs(analytic - marched);
    partly += analytic > 0.0 && analytic < 1.0;
    hidden += analytic == 0.0;
  }
  EXPECT_LT(total_difference / columns, 0.01);
  // The world is not trivially open or closed at these distances.
  EXPECT_GT(partly + hidden, 5);
}

GridGeometry lane() { return GridGeometry{16, 16, 15.0}; }

// A sensor that reads xi exactly (noise sigma ~ 1e-4), no location noise.
SensorModel exactReader() {
  SensorModel m;
  m.target_detection.coefficient = m.empty_detection.coefficient = 1e-9;
  m.location.radial_sigma_cells = 0.0;
  return m;
}

int rowOf(const Measurement& m, int cell) {
  const auto it = std::find(m.cells.begin(), m.cells.end(), cell);
  return it == m.cells.end() ? -1 : static_cast<int>(it - m.cells.begin());
}

// A target behind a trunk reads as an empty cell every time; half behind it,
// it is seen in the share of views its visibility says.
TEST(SimulatedSensor, HiddenTargetReadsAsTheBackground) {
  const GridGeometry grid = lane();
  const SensingAction action{grid.index(2, 8), Heading::kEast};
  const int target = grid.index(4, 8);  // 30 m east of the camera
  const World world = World::fromTargets(grid, {target});
  const Eigen::Vector2d camera = grid.cellCenterMeters(action.cell), foot = grid.cellCenterMeters(target);
  const Eigen::Vector2d mid = 0.5 * (camera + foot);
  const SimulatedSensor open(world, exactReader());
  const SimulatedSensor behind(world, exactReader(),
                               std::make_shared<const Occluders>(kFlat, std::vector<SceneryObject>{post(mid, 0.6, 3.0)}));
  // A trunk 0.6 m in radius half way: every ray passes within 0.1 m of its axis.
  Rng rng(5);
  for (int i = 0; i < 50; ++i) {
    const Measurement seen = open.sense(action, 0, i, rng);
    const Measurement hidden = behind.sense(action, 0, i, rng);
    EXPECT_TRUE(seen.visibility.empty());
    ASSERT_EQ(hidden.visibility.size(), hidden.cells.size());
    const int q = rowOf(hidden, target);
    ASSERT_GE(q, 0);
    EXPECT_GT(seen.y[static_cast<size_t>(rowOf(seen, target))], 0.99);
    EXPECT_EQ(hidden.visibility[static_cast<size_t>(q)], 0.0);
    EXPECT_LT(hidden.y[static_cast<size_t>(q)], 0.01) << "a hidden target reads as the background";
    for (double y : hidden.y) EXPECT_LT(y, 0.01);  // perceived nowhere else either
    EXPECT_EQ(hidden.visibility[static_cast<size_t>(rowOf(hidden, grid.index(4, 9)))], 1.0);  // beside it
  }
  // A trunk 0.3 m in radius 0.33 m to the left of the line half way: the
  // rays through the samples o = -0.2 .. 0.2 m across (left positive) pass
  // |0.33 - o / 2| m from its axis, 0.28 and 0.23 m (hidden) for o = 0.1 and
  // 0.2, >= 0.33 m for the others: visibility 3/5, and the target is seen in
  // that share of views.
  const SimulatedSensor part(world, exactReader(),
                             std::make_shared<const Occluders>(
                                 kFlat, std::vector<SceneryObject>{post(mid + Eigen::Vector2d(0.0, 0.33), 0.3, 3.0)}));
  const Measurement probe = part.sense(action, 0, 0, rng);
  const double v = probe.visibility[static_cast<size_t>(rowOf(probe, target))];
  ASSERT_NEAR(v, 0.6, 1e-12);
  const int views = 2000;
  int detected = 0;
  for (int i = 0; i < views; ++i) {
    const Measurement m = part.sense(action, 0, i, rng);
    detected += m.y[static_cast<size_t>(rowOf(m, target))] > 0.5;
  }
  EXPECT_NEAR(static_cast<double>(detected) / views, v, 4.0 * std::sqrt(v * (1.0 - v) / views));
}

// Occluders that hide nothing change no reading: the same random numbers,
// every row's visibility 1.
TEST(SimulatedSensor, OpenFieldOccludersChangeNoReading) {
  const GridGeometry grid = lane();
  Rng world_rng(3);
  const World world = World::random(grid, 5, world_rng);
  const SensorModel model;  // the paper's, location noise 1 cell
  const SimulatedSensor open(world, model);
  const SimulatedSensor empty(world, model, std::make_shared<const Occluders>(kFlat, std::vector<SceneryObject>{}));
  Rng a(9), b(9), actions(4);
  const ActionSet set(grid, model.fov);
  for (int i = 0; i < 200; ++i) {
    const SensingAction action = randomAction(set, actions);
    const Measurement ma = open.sense(action, 0, i, a), mb = empty.sense(action, 0, i, b);
    EXPECT_EQ(ma.y, mb.y);
    EXPECT_EQ(mb.visibility, std::vector<double>(mb.cells.size(), 1.0));
  }
}

class UnikSimOccluders : public test::ToolTest {
 protected:
  UnikSimOccluders() : ToolTest("unik_sim_occluders_test") {}
  int run(const std::string& args) { return runTool(UNIK_SIM_EXECUTABLE, args); }
};

TEST_F(UnikSimOccluders, BadFlagsAreUsageErrorsNamingTheFlag) {
  const std::string out = (dir_ / "out.csv").string();
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"--trees -1", "--trees"},       {"--trees 2001", "--trees"},     {"--trees x", "--trees"},
      {"--trees nan", "--trees"},      {"--trees", "--trees"},          {"--terrain 0.9", "--terrain"},
      {"--terrain -0.1", "--terrain"}, {"--terrain inf", "--terrain"},  {"--terrain 1e", "--terrain"},
      {"--trees 50 --agent-visibility seen", "--agent-visibility"},
      {"--agent-visibility blind", "--agent-visibility"},
      {"--trees 50 --reliability", "--trees"},
  };
  for (const auto& [args, flag] : bad) {
    EXPECT_EQ(run(args + " --out " + out), 2) << args << "\n" << output_;
    EXPECT_NE(output_.find(flag), std::string::npos) << args << "\n" << output_;
    EXPECT_TRUE(std::filesystem::is_empty(dir_)) << args;
  }
  EXPECT_EQ(run("--trees 10 --figure fig2a --out " + dir_.string()), 2) << output_;
  EXPECT_NE(output_.find("--trees"), std::string::npos) << output_;
}

// The same measurements with and without the visibility: exact and blind
// differ only in what the filters are told, and each run is reproducible.
TEST_F(UnikSimOccluders, ExactAndBlindRunOnTheSameWorlds) {
  const std::string base = "--grid 8x8 --targets 2 --trials 3 --max-measurements 60 --every 20 --inference occupancy "
                           "--trees 150 --terrain 0.5 --seed 2 ";
  const std::string exact = (dir_ / "exact.csv").string(), again = (dir_ / "again.csv").string(),
                    blind = (dir_ / "blind.csv").string();
  ASSERT_EQ(run(base + "--out " + exact), 0) << output_;
  ASSERT_EQ(run(base + "--agent-visibility exact --threads 2 --out " + again), 0) << output_;
  ASSERT_EQ(run(base + "--agent-visibility blind --out " + blind), 0) << output_;
  auto slurp = [](const std::string& path) {
    std::ifstream in(path);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  EXPECT_EQ(slurp(exact), slurp(again)) << "exact is the default, any thread count";
  std::ifstream in(blind);
  std::vector<CsvRow> rows;
  std::string error;
  ASSERT_TRUE(readCsv(in, &rows, &error)) << error;
  EXPECT_FALSE(rows.empty());
}

}  // namespace
}  // namespace unik
