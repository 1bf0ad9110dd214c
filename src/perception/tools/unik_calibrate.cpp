// unik_calibrate: measures the detector's confidence against distance on
// rendered camera-world views and on the annotated UE4/AirSim images, fits
// sigma^2(l) = coefficient * l^exponent of the estimator's detection model
// (paper eq. 1), and writes the YAML the estimator loads, the samples and a
// plot of the fit.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <sys/stat.h>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "unik_search/core/action.hpp"
#include "unik_search/core/rng.hpp"
#include "unik_search/perception/calibration.hpp"
#include "unik_search/perception/calibration_report.hpp"
#include "unik_search/perception/cli_options.hpp"
#include "unik_search/perception/error.hpp"
#include "unik_search/perception/pfm.hpp"
#include "unik_search/perception/pipeline.hpp"
#include "unik_search/perception/renderer.hpp"

#ifndef UNIK_SOURCE_DIR
#define UNIK_SOURCE_DIR "."
#endif

namespace {

using namespace unik;
using namespace unik::perception;

const char* const kUsage =
    "usage: unik_calibrate [--out-dir DIR] [--views N] [--seed S] [--input-size N|WxH] [--confidence X]\n"
    "                      [--hfov DEG] [--fov-half-angle DEG] [--fit targets|all] [--ue4-dir DIR]\n"
    "                      [--no-ue4] [--no-plot] [--tiles on|off] [--trees D] [--lighting X]\n"
    "                      [--terrain A] [--ground-relief M] [--person-check on|off]\n"
    "Measures detector confidence against distance and fits sigma^2(l) = coefficient * l^exponent\n"
    "(paper eq. 1, l in cells) for the estimator. Writes DIR/detection_noise.yaml (load it into the\n"
    "estimator's namespace: it sets sensor/detection_coefficient and sensor/detection_exponent),\n"
    "DIR/samples.csv and DIR/detection_noise.png.\n"
    "  --out-dir DIR     output directory (default results/calibration)\n"
    "  --views N         rendered sensing actions, 3 people in each field of view (default 160)\n"
    "  --seed S          random seed of the rendered views (default 1)\n"
    "  --input-size      detector input, N or WxH, multiples of 32 (default 960x544)\n"
    "  --confidence X    detector confidence threshold (default 0.2)\n"
    "  --hfov DEG        rendered camera's horizontal field of view (default 90, AirSim's; the grid\n"
    "                    field of view is 90 deg with cells on its +-45 deg edges, which a 90 deg\n"
    "                    camera sees only half of)\n"
    "  --fov-half-angle DEG  the grid field of view's half angle (default 45; 44 leaves out the\n"
    "                    diagonal cells on the edges, as config/sensor/camera.yaml does)\n"
    "  --fit WHAT        targets (default): targets and empty cells fitted apart, written as\n"
    "                    sensor/detection_* (how the detector's confidence in a person falls with\n"
    "                    distance, the curve of the paper's Fig. 1c) and sensor/empty_detection_*;\n"
    "                    all: one fit to every row (with few false positives this flattens\n"
    "                    sigma^2(l) and makes far empty readings look reliable)\n"
    "  --ue4-dir DIR     the UE4/AirSim images (default ../shared/data/ue4_airsim)\n"
    "  --no-ue4          rendered views only\n"
    "  --no-plot         skip the PNG (needs python3 with matplotlib)\n"
    "  --tiles on|off    far sight: enlarged tiles of the horizon band besides the full frame\n"
    "                    (default on, as detector_node). Per distance band the detected share of\n"
    "                    targets and the false alarms of empty rows go to stdout and DIR/bands.md\n"
    "  --trees D         rendered world with D trees per hectare (and bushes, rocks, posts) placed by\n"
    "                    the seed; targets less than half visible count as occluded (default 0)\n"
    "  --lighting X      lighting varied by the seed, 0 to 1 (default 0)\n"
    "  --terrain A       undulating ground, heights within +-A metres by the seed (default 0: flat)\n"
    "  --ground-relief M the band of the rendered views holds people on ground up to M metres above\n"
    "                    or below the camera's (default: the --terrain amplitude; the UE4 images: 0)\n"
    "  --person-check on|off  leave out detections whose box at its depth is no standing person's\n"
    "                    height or does not stand on the ground (default: detector_node's). Every detection of the\n"
    "                    rendered views, with its metric height and place, goes to DIR/detections.csv\n";

int usageError(const std::string& message) {
  std::cerr << "unik_calibrate: " << message << "\n" << kUsage;
  return 2;
}

bool parseUnsigned(const std::string& text, long* value) {
  if (text.empty() || text.size() > 9 || text.find_first_not_of("0123456789") != std::string::npos) return false;
  *value = std::atol(text.c_str());
  return true;
}

bool isDirectory(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

// Rendered views: a random feasible action of the 16x16 grid with people in
// three random cells of its field of view; every field-of-view row is a
// sample (target or empty) with the Measurement's y.
// One line of DIR/detections.csv per detection: what the person check
// measured and where the detection landed (a target's cell, an empty cell,
// or none: outside the field of view, no depth, refused by the check).
// The share of a box's pixels with a depth return within the box-depth
// cluster tolerance of `depth_m` (a person's box holds its body and farther
// background; a trunk before a bush two near surfaces).
double depthShare(const cv::Mat& depth, const cv::Rect& box, double depth_m, const BoxDepthParams& params) {
  const cv::Rect r = box & cv::Rect(0, 0, depth.cols, depth.rows);
  const double tolerance = std::max(params.cluster_tolerance_m, params.cluster_tolerance_relative * depth_m);
  int near = 0;
  for (int v = r.y; v < r.y + r.height; ++v) {
    for (int u = r.x; u < r.x + r.width; ++u) near += std::abs(depth.at<float>(v, u) - depth_m) <= tolerance;
  }
  return r.area() > 0 ? static_cast<double>(near) / r.area() : 0.0;
}

void writeDetectionRows(std::ostream& csv, int view, const PipelineOutput& out, const std::vector<int>& targets,
                        const std::vector<int>& hidden, double cell_size_m, const cv::Mat& depth,
                        const BoxDepthParams& box_depth) {
  auto row = [&](const LocatedDetection& l, const PersonShape& shape, PersonVerdict verdict, int cell,
                 const char* placement) {
    const bool target = std::find(targets.begin(), targets.end(), cell) != targets.end();
    const bool occluded = std::find(hidden.begin(), hidden.end(), cell) != hidden.end();
    auto opt = [](const std::optional<double>& x) { return x ? std::to_string(*x) : std::string(); };
    const cv::Rect& b = l.detection.box;
    csv << view << "," << l.detection.confidence << "," << b.x << "," << b.y << "," << b.width << "," << b.height
        << "," << opt(l.depth_m) << "," << (l.range_m ? std::to_string(*l.range_m / cell_size_m) : "") << ","
        << opt(shape.height_m) << "," << opt(shape.bottom_height_m) << "," << toString(verdict) << "," << placement
        << "," << cell << "," << (cell < 0 ? "none" : target ? (occluded ? "occluded_target" : "target") : "empty")
        << "," << (l.depth_m ? std::to_string(depthShare(depth, b, *l.depth_m, box_depth)) : "") << "\n";
  };
  for (size_t i = 0; i < out.result.placed.size(); ++i) {
    const PlacedDetection& p = out.result.placed[i];
    row(p.located, out.shapes[i], PersonVerdict::kPerson, p.placement == Placement::kInView ? p.cell : -1,
        toString(p.placement));
  }
  for (const RefusedDetection& r : out.refused) row(r.located, r.shape, r.verdict, -1, "refused");
}

std::vector<CalibrationSample> renderedSamples(DetectionPipeline& pipeline, const CameraRenderer& renderer,
                                               const GridGeometry& grid, int views, uint64_t seed,
                                               double* pipeline_seconds, std::string* band,
                                               std::ostream& detections_csv) {
  const ActionSet actions(grid, pipeline.params().measurement.fov);
  Rng rng(seed);
  std::vector<CalibrationSample> samples;
  for (int view = 0; view < views; ++view) {
    const SensingAction action =
        SensingAction::fromId(actions.feasibleIds()[rng.uniformInt(actions.feasibleIds().size())]);
    std::vector<FovCell> fov = actions.fov(action.id());
    std::vector<int> targets;
    for (int k = 0; k < 3 && !fov.empty(); ++k) {
      const size_t pick = rng.uniformInt(fov.size());
      targets.push_back(fov[pick].cell);
      fov.erase(fov.begin() + static_cast<std::ptrdiff_t>(pick));
    }
    const CameraPose2D pose = cameraPoseForAction(grid, action);
    const RgbdFrame frame = renderer.render(grid, targets, pose);
    const CameraMount mount{renderer.params().camera_height_m, 0.0};
    const auto start = std::chrono::steady_clock::now();
    const PipelineOutput out =
        pipeline.process(frame.bgr, frame.depth_m, frame.intrinsics, grid, action, pose, mount, 0, 0, nullptr);
    *pipeline_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    *band = describeBand(out.band, out.tiles);  // the same in every view: a level camera, one height
    writeDetectionRows(detections_csv, view, out, targets, frame.occluded_cells, grid.cell_size_m, frame.depth_m,
                       pipeline.params().box_depth);
    const Measurement& m = out.result.measurement;
    for (size_t q = 0; q < m.cells.size(); ++q) {
      const bool target = std::find(targets.begin(), targets.end(), m.cells[q]) != targets.end();
      const bool hidden = std::find(frame.occluded_cells.begin(), frame.occluded_cells.end(), m.cells[q]) !=
                          frame.occluded_cells.end();
      samples.push_back({m.ranges[q], target, m.y[q], "rendered", hidden});
    }
    if ((view + 1) % 20 == 0) std::cerr << "  rendered views: " << view + 1 << "/" << views << "\n";
  }
  return samples;
}

// The annotated people of config/perception/ue4_airsim_people.csv: the
// strongest detection whose box holds the annotated torso pixel (0 when
// missed), at the person's ground range from the PFM depth.
std::vector<CalibrationSample> ue4Samples(YoloDetector& detector, const std::string& dir, double cell_size_m,
                                          const TilingParams& tiling) {
  std::vector<CalibrationSample> samples;
  const std::string annotations = std::string(UNIK_SOURCE_DIR) + "/config/perception/ue4_airsim_people.csv";
  std::ifstream in(annotations);
  if (!in) throw PerceptionError("cannot open the UE4 annotations '" + annotations + "'");
  std::map<std::string, std::vector<Detection>> cache;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream fields(line);
    std::string image, u, v, depth;
    std::getline(fields, image, ',');
    std::getline(fields, u, ',');
    std::getline(fields, v, ',');
    std::getline(fields, depth, ',');
    if (!cache.count(image)) {
      const cv::Mat bgr = cv::imread(dir + "/" + image, cv::IMREAD_COLOR);
      if (bgr.empty()) throw PerceptionError("cannot read UE4 image '" + dir + "/" + image + "'");
      // The UE4 camera is level, 1.9 m above the ground: the ground's depth in
      // the bottom rows of every image gives h = z (v - cy) / fy = 1.75-1.95 m
      // on every row, so no pitch.
      const CameraIntrinsics k = CameraIntrinsics::fromHorizontalFov(bgr.cols, bgr.rows, 90.0);
      cache[image] = tiling.enabled ? detectTiled(detector, bgr, k, CameraMount{1.9, 0.0}, cell_size_m, tiling).detections
                                    : detector.detect(bgr);
    }
    const cv::Point torso(std::stoi(u), std::stoi(v));
    double y = 0.0;
    for (const Detection& d : cache[image]) {
      if (d.box.contains(torso)) y = std::max(y, d.confidence);
    }
    const CameraIntrinsics k = CameraIntrinsics::fromHorizontalFov(1280, 720, 90.0);
    const double range_m = k.groundRange(torso.x, torso.y, std::stod(depth), DepthKind::kPlanar);
    samples.push_back({range_m / cell_size_m, true, y, "ue4"});
  }
  return samples;
}

std::string describe(const NoiseFit& fit) {
  std::ostringstream out;
  out << "coefficient " << std::setprecision(4) << fit.model.coefficient << ", exponent " << fit.model.exponent
      << " (sigma at 1/2/3/5 cells: " << std::sqrt(fit.model.variance(1)) << " / " << std::sqrt(fit.model.variance(2))
      << " / " << std::sqrt(fit.model.variance(3)) << " / " << std::sqrt(fit.model.variance(5)) << "; "
      << fit.samples << " samples, " << fit.targets << " targets, log-likelihood " << fit.log_likelihood << ")";
  if (fit.upper_bound) {
    out << "; no false alarm in any of them, so no maximum-likelihood fit: the largest constant sigma with "
        << kNoFalseAlarmConfidence * 100 << "% confidence";
  }
  return out.str();
}

}  // namespace

int main(int argc, char** argv) {
  std::string out_dir = "results/calibration", ue4_dir = std::string(UNIK_SOURCE_DIR) + "/../shared/data/ue4_airsim";
  long views = 160, seed = 1;
  bool use_ue4 = true, plot = true, targets_only = true, relief_given = false;
  PipelineParams params;
  params.tiling.enabled = kDetectorNodeTiles;
  params.person_check.enabled = kDetectorNodePersonCheck;
  RendererParams render_params;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::cout << kUsage;
      return 0;
    }
    if (arg == "--no-ue4") {
      use_ue4 = false;
      continue;
    }
    if (arg == "--no-plot") {
      plot = false;
      continue;
    }
    if (i + 1 >= argc) return usageError("missing value after " + arg);
    const std::string value = argv[++i];
    if (arg == "--out-dir") {
      out_dir = value;
    } else if (arg == "--views") {
      if (!parseUnsigned(value, &views) || views < 1) return usageError("--views must be a positive integer");
    } else if (arg == "--seed") {
      if (!parseUnsigned(value, &seed)) return usageError("--seed must be a non-negative integer");
    } else if (arg == "--input-size") {
      const auto x = value.find('x');
      long w = 0, h = 0;
      if (!parseUnsigned(value.substr(0, x), &w) || !parseUnsigned(x == std::string::npos ? value : value.substr(x + 1), &h)) {
        return usageError("--input-size must be N or WxH");
      }
      params.detector.input_width = static_cast<int>(w);
      params.detector.input_height = static_cast<int>(h);
    } else if (arg == "--confidence") {
      char* end = nullptr;
      params.detector.confidence_threshold = std::strtod(value.c_str(), &end);
      if (end != value.c_str() + value.size()) return usageError("--confidence must be a number");
    } else if (arg == "--hfov") {
      char* end = nullptr;
      render_params.hfov_deg = std::strtod(value.c_str(), &end);
      if (end != value.c_str() + value.size() || !render_params.validate().empty()) {
        return usageError("--hfov must be a number of degrees in (1, 170)");
      }
    } else if (arg == "--fov-half-angle") {
      char* end = nullptr;
      params.measurement.fov.half_angle_deg = std::strtod(value.c_str(), &end);
      if (end != value.c_str() + value.size() || !params.measurement.fov.validate().empty()) {
        return usageError("--fov-half-angle must be a number of degrees in (0, 180]");
      }
    } else if (arg == "--fit") {
      if (value != "targets" && value != "all") return usageError("--fit must be targets or all");
      targets_only = value == "targets";
    } else if (arg == "--ue4-dir") {
      ue4_dir = value;
    } else if (arg == "--trees" || arg == "--lighting" || arg == "--terrain") {
      if (const std::string e = parseSceneryOption(arg, value, &render_params); !e.empty()) return usageError(e);
    } else if (arg == "--person-check") {
      if (const std::string e = parsePersonCheckOption(value, &params.person_check); !e.empty()) return usageError(e);
    } else if (arg == "--tiles") {
      if (const std::string e = parseTilesOption(value, &params.tiling); !e.empty()) return usageError(e);
    } else if (arg == "--ground-relief") {
      if (const std::string e = parseGroundReliefOption(value, &params.tiling); !e.empty()) return usageError(e);
      relief_given = true;
    } else {
      return usageError("unknown option '" + arg + "'");
    }
  }
  if (const std::string e = params.validate(); !e.empty()) return usageError(e);
  if (const std::string e = settleRenderedGroundRelief(relief_given, render_params, &params.tiling); !e.empty()) {
    return usageError(e);
  }
  // The UE4 field's relief is not the rendered world's: flat unless given.
  TilingParams ue4_tiling = params.tiling;
  if (!relief_given) ue4_tiling.ground_relief_m = 0.0;

  try {
    if (!isDirectory(out_dir) && std::system(("mkdir -p '" + out_dir + "'").c_str()) != 0) {
      throw PerceptionError("cannot create output directory '" + out_dir + "'");
    }
    DetectionPipeline pipeline(params);
    const GridGeometry grid;  // 16x16 cells of 15 m, the paper's UE4 field
    std::cerr << "unik_calibrate: cutting people out of the pedestrian video\n";
    const SpriteLibrary sprites = detectableSprites(SpriteLibrary::fromVideo(SpriteLibrary::findDefaultVideo()),
                                                    pipeline.detector(), render_params, 15.0, 0.5);
    render_params.world_seed = static_cast<uint64_t>(seed);
    const CameraRenderer renderer(render_params, sprites);
    double pipeline_s = 0.0;
    std::string band;
    std::ofstream detections_csv(out_dir + "/detections.csv");
    detections_csv << "view,confidence,x,y,width,height,depth_m,range_cells,height_m,bottom_height_m,verdict,"
                      "placement,cell,row,depth_share\n";
    std::vector<CalibrationSample> samples = renderedSamples(pipeline, renderer, grid, static_cast<int>(views),
                                                             static_cast<uint64_t>(seed), &pipeline_s, &band,
                                                             detections_csv);
    if (!detections_csv) throw PerceptionError("cannot write " + out_dir + "/detections.csv");
    const double threshold = params.detector.confidence_threshold;
    auto rows_of = [](const std::vector<CalibrationSample>& all, bool target) {
      std::vector<CalibrationSample> t;
      for (const CalibrationSample& s : all) {
        if (s.target == target) t.push_back(s);
      }
      return t;
    };
    // Targets and empty cells get their own sigma^2(l) (SensorModel); the
    // "all rows" fit is reported for comparison.
    const NoiseFit target_fit = fitDetectionNoise(rows_of(samples, true), threshold);
    const NoiseFit empty_fit = fitDetectionNoise(rows_of(samples, false), threshold);
    std::vector<std::string> comment = {
        "Detection noise of YOLOv3-tiny (" + std::to_string(params.detector.input_width) + "x" +
            std::to_string(params.detector.input_height) + " input, confidence threshold " +
            std::to_string(threshold).substr(0, 4) + ", rendered camera " +
            std::to_string(render_params.hfov_deg).substr(0, 5) + " deg, grid field of view +-" +
            std::to_string(params.measurement.fov.half_angle_deg).substr(0, 4) + " deg" +
            (params.tiling.enabled ? ", full frame plus the horizon band's tiles" : ", full frame only") +
            (params.person_check.enabled ? ", person check" : "") +
            (render_params.tree_density_per_ha > 0 ? ", " + std::to_string(render_params.tree_density_per_ha).substr(0, 5) + " trees/ha" : "") +
            (render_params.terrain_amplitude_m > 0 ? ", terrain +-" + std::to_string(render_params.terrain_amplitude_m).substr(0, 4) + " m" : "") +
            ") fitted by unik_calibrate",
        "to paper eq. 1, sigma^2(l) = coefficient * l^exponent, l in cells of " +
            std::to_string(grid.cell_size_m).substr(0, 4) + " m, by maximum likelihood",
        "(one-sided Gaussian; outputs below the threshold censored). Written below: the fits to the rendered " +
            std::string(targets_only ? "target rows (detection_*) and empty rows (empty_detection_*)" : "rows, all in one") +
            " (the camera world of world_node).",
        "rendered views (" + std::to_string(views) + ", seed " + std::to_string(seed) + "), target rows: " +
            describe(target_fit),
        "rendered views, empty rows: " + describe(empty_fit),
        "rendered views, all rows: " + describe(fitDetectionNoise(samples, threshold))};
    const std::string yaml_path = out_dir + "/detection_noise.yaml";
    if (targets_only) {
      std::ofstream(yaml_path) << detectionNoiseYaml(target_fit.model, threshold, comment, empty_fit.model);
    } else {
      std::ofstream(yaml_path) << detectionNoiseYaml(fitDetectionNoise(samples, threshold).model, threshold, comment);
    }
    std::vector<CalibrationSample> real;
    if (use_ue4) {
      if (!isDirectory(ue4_dir)) {
        std::cerr << "unik_calibrate: no UE4 images at " << ue4_dir << "; rendered views only (--no-ue4 to silence)\n";
      } else {
        real = ue4Samples(pipeline.detector(), ue4_dir, grid.cell_size_m, ue4_tiling);
        int found = 0;
        for (const CalibrationSample& s : real) found += s.y > 0.0;
        const NoiseFit real_fit = fitDetectionNoise(real, threshold);
        std::vector<std::string> real_comment = comment;
        real_comment.resize(3);
        real_comment[2] = "(one-sided Gaussian; outputs below the threshold censored). Written below: the fit to the UE4 people "
                          "(no empty cells are annotated, so detection_* holds for empty cells too).";
        real_comment.push_back("UE4/AirSim images (" + ue4_dir + "): " + std::to_string(found) + " of " +
                               std::to_string(real.size()) + " annotated people detected, 0.07 to 2.3 cells away");
        real_comment.push_back("target rows: " + describe(real_fit));
        comment.push_back(real_comment.back());
        std::ofstream(out_dir + "/detection_noise_ue4.yaml") << detectionNoiseYaml(real_fit.model, threshold, real_comment);
        std::cout << real_comment[3] << "\nUE4 " << real_comment[4] << "\n";
        samples.insert(samples.end(), real.begin(), real.end());
      }
    }
    {
      std::ofstream csv(out_dir + "/samples.csv");
      csv << "source,range_cells,target,y\n";
      for (const CalibrationSample& s : samples) {
        csv << s.source << "," << s.range_cells << "," << s.target << "," << s.y << "\n";
      }
      if (!csv) throw PerceptionError("cannot write " + out_dir + "/samples.csv");
    }
    for (size_t i = 3; i < 6; ++i) std::cout << comment[i] << "\n";
    {
      std::ostringstream world;
      world << render_params.tree_density_per_ha << " trees/ha";
      if (render_params.terrain_amplitude_m > 0) world << ", terrain +-" << render_params.terrain_amplitude_m << " m";
      const std::string mode = std::string(params.tiling.enabled ? "tiled" : "full frame") +
                               (params.person_check.enabled ? ", person check" : "") + ", " + world.str();
      std::ostringstream tiled;
      if (params.tiling.enabled) tiled << " (" << band << ", ground relief " << params.tiling.ground_relief_m << " m)";
      std::ostringstream bands;
      bands << formatBandCounts("Rendered views (" + std::to_string(views) + ", seed " + std::to_string(seed) + "), " +
                                    mode + tiled.str() + ", " + std::to_string(params.detector.input_width) + "x" +
                                    std::to_string(params.detector.input_height) + "; image -> Measurement " +
                                    std::to_string(static_cast<int>(std::lround(1000.0 * pipeline_s / views))) +
                                    " ms per frame (mean):",
                                countByDistance(samples, defaultDistanceBands(), "rendered"));
      if (!real.empty()) {
        bands << "\n" << formatBandCounts("UE4 people, " + mode + ":", countByDistance(real, defaultDistanceBands()));
      }
      std::cout << bands.str();
      std::ofstream(out_dir + "/bands.md") << bands.str();
    }
    std::cout << "wrote " << yaml_path << (real.empty() ? "" : ", " + out_dir + "/detection_noise_ue4.yaml")
              << " and " << out_dir << "/samples.csv\n";
    if (plot) {
      const char* python = std::getenv("UNIK_PYTHON");
      const std::string command = std::string(python && python[0] ? python : "/usr/bin/python3") + " '" + std::string(UNIK_SOURCE_DIR) + "/scripts/plot_calibration.py' '" +
                                  out_dir + "/samples.csv' '" + yaml_path + "' '" + out_dir + "/detection_noise.png' " +
                                  std::to_string(params.detector.confidence_threshold);
      if (std::system(command.c_str()) != 0) {
        throw PerceptionError("plotting failed (python3 with matplotlib needed; --no-plot skips it): " + command);
      }
      std::cout << "wrote " << out_dir << "/detection_noise.png\n";
    }
  } catch (const PerceptionError& e) {
    std::cerr << "unik_calibrate: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
