// unik_sim: the paper's simulation experiments (Figs. 2-4) and custom runs.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "unik_search/core/calibration.hpp"
#include "unik_search/core/experiment.hpp"
#include "unik_search/core/sensor_file.hpp"

namespace fs = std::filesystem;
using namespace unik;

namespace {

const char* kUsage = R"(usage:
  unik_sim [OPTIONS] --out FILE.csv        run an experiment
  unik_sim --figure NAME [OPTIONS] --out DIR
                                           a paper figure: DIR/NAME.csv, DIR/NAME.png
  unik_sim merge [--figure NAME] --out FILE|DIR SHARD.csv...
                                           join shard CSVs (identical to a single run)
  unik_sim --reliability [OPTIONS] --out FILE.csv
                                           occupancy filter reliability diagram data
                                           (--grid, --trials, --max-measurements, noise
                                           and occupancy options apply; FILE.png too)

figures: fig2a fig2b fig3a fig3b fig4a fig4b regime all (all: the paper's six, occupancy an extra curve)
  regime: measurements to full recovery of every method, random actions, k 1/5/10, T 1500,
          sigma^2 coefficient 0.0025..0.04 l^2 x r_u 0..1.5 plus the calibrated sensors

options (defaults in brackets):
  --grid WxH               grid size in cells, W, H >= 1, at most 2^20 cells [16x16]
  --cell-size M            cell side in metres [15]
  --targets K              number of targets (unknown to the agents) [5]
  --agents J               team size [1]
  --policy random|ts       action selection [random]
  --inference LIST         comma-separated: unik,nats,lu,occupancy,robust,calibrated,exact
                           or default (the robots' default method, occupancy) [unik]
                           (robust: occupancy with clutter and a miss floor in its likelihood;
                           exact: the exact Bayes posterior over target sets of at most
                           --exact-max-targets cells, small grids, --policy random only)
  --exact-max-targets K    the exact posterior's K_max, 1..4 (more targets: prior 0) [2]
  --trials N               trials [50]
  --max-measurements T     team measurement budget per trial [500]
  --every E                a CSV row every E team measurements [10]
  --seed S                 base seed (non-negative integer) [7]
  --threads N              worker threads; output is identical for any N [1]
  --comm-loss P            probability that a send to one teammate is lost [0]
  --comm-delay D           delivery delay, in mean action durations [0]
  --travel-penalty A       travel cost weight alpha [0]
  --sensor NAME|FILE       ground-truth sensor: a name (paper, precise, camera:
                           config/sensor/NAME.yaml, as scripts/demo names them), the sensor: group
                           of any such file, or a calibration
                           config/perception/detection_noise_*.yaml (keys it lacks
                           keep the paper's values) [the paper's sensor]
  --agent-sensor NAME|FILE the sensor the agents' filters and planners model, read the same way
                           from the paper's values (model mismatch) [the ground-truth sensor]
  --detection-coefficient C, --detection-exponent P
                           ground truth sigma^2(l) = C l^P for targets and empty cells [0.005, 2]
  --empty-detection-coefficient C, --empty-detection-exponent P
                           ground truth sigma^2(l) of empty cells alone [as targets]
  --fov-half-angle DEG     ground-truth field of view half-angle [45]
  --fov-range CELLS        ground-truth field of view range [5]
  --location-noise R       ground-truth radial location noise r_u [cells] [1]
  --confidence-gamma G     the world's detector reports y^G instead of y (before its report
                           threshold); the agents' model is not told [1: off]
  --false-alarm-rate P     the world's clutter: a share P of empty rows reads a value drawn
                           uniformly from [threshold, 1); the agents' model is not told [0: off]
  --support-rule RULE      occupancy's reported support: probability (p >= 0.5) or
                           max_half (> max / 2, the other methods' rule) [probability]
  --occupancy-prior P      occupancy's (and robust's) prior probability per cell [0.02]
  --robust-false-alarm E   robust's clutter share of empty rows in its likelihood [0.1]
  --robust-miss E          robust's miss floor of targets in its likelihood [0.05]
  --trees D                scenery of D trees per hectare (and as many bushes, half as many rocks,
                           a tenth as many posts: the renderer's), placed per trial from its world's
                           seed; trunks, crowns, bushes, rocks and posts hide what is behind them
                           from the camera (1.8 m up), 0..2000 [0: none]
  --terrain A              undulating ground of amplitude A metres (the renderer's height field,
                           wavelengths 20-80 m), per trial from its world's seed; crests hide what
                           is behind them, 0 <= A < 0.9 (half the camera's height) [0: flat]
  --agent-visibility MODE  exact|blind: with --trees or --terrain, the filters are told each row's
                           visibility, or not (every row read as fully seen, as before), on the
                           same measurements [exact]
  --detection-noise MODE   clipped|truncated: one-sided noise clipped to [0, 1] (the paper's) or
                           drawn from the half-normal truncated to [0, 1] [clipped]
  --sweep-location-noise L comma-separated r_u values; adds a location_noise column
                           and plots measurements to recovery vs r_u (FILE.png)
  --stop-at-recovery       end a trial at the team's first full recovery (held recovery is
                           then unknown: held_recovery -1 unless the trial ran to T)
  --declare-delta D        the team declares the search done the first time a robot's belief
                           gives P(done) >= 1 - D (docs/declaration.md); 0 < D < 0.5 [0.05]
  --declare-persist N      declare only once that holds at N consecutive integrations with the
                           same reported targets, 1..100000 (more conservative) [1]
  --lookahead MODE         TS-UnIK look-ahead Sigma_z: detection_only|sample_detections [detection_only]
  --swap-weighting MODE    UnIK swap probabilities: radial_gaussian|uniform [radial_gaussian]
  --location-model on|off  UnIK/LU location-uncertainty terms in Sigma_z (off: a plain Kalman
                           filter with the detection variances, an ablation) [on]
  --shard I/N              run trials with trial % N == I (0 <= I < N)
  --no-plot                figures and sweeps: write the CSV only
  --print-sensor           print the ground-truth sensor and the agents' model of it, then exit
  --help                   this text

Flags override --sensor; without --agent-sensor the agents model the overridden sensor
(all but --confidence-gamma and --false-alarm-rate: the world's alone).
CSV columns: inference,policy,agents,targets,trial,measurements,full_recovery,held_recovery,
             declared [,location_noise] [,sensor]
  rows every E measurements, at the first and the held recovery, at the declaration and
  at the last;
  held_recovery: 1 from the measurement after which full recovery never drops again
  within T, else 0; -1 (unknown) in a trial that stopped at recovery before T
  declared: 1 from the measurement at which the team declared the search done, else 0;
  -1 (unknown) in a trial that stopped at recovery before T without declaring
)";

struct UsageError {
  std::string message;
};

[[noreturn]] void usageError(const std::string& message) { throw UsageError{message}; }

long long parseInteger(const std::string& flag, const std::string& text, long long lo, long long hi) {
  if (text.empty() || text.size() > 18) usageError(flag + ": '" + text + "' is not an integer");
  size_t pos = 0;
  long long v = 0;
  try {
    v = std::stoll(text, &pos);
  } catch (...) {
    usageError(flag + ": '" + text + "' is not an integer");
  }
  if (pos != text.size()) usageError(flag + ": '" + text + "' is not an integer");
  if (v < lo || v > hi) {
    usageError(flag + ": " + text + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  return v;
}

double parseReal(const std::string& flag, const std::string& text, double lo, double hi) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end == nullptr || *end != '\0' || !std::isfinite(v)) {
    usageError(flag + ": '" + text + "' is not a number");
  }
  if (v < lo || v > hi) {
    usageError(flag + ": " + text + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  return v;
}

std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> parts;
  std::stringstream ss(text);
  std::string part;
  while (std::getline(ss, part, ',')) parts.push_back(part);
  if (parts.empty() || text.back() == ',') parts.push_back("");
  return parts;
}

struct Options {
  GridGeometry grid;
  int targets = 5;
  int agents = 1;
  Policy policy = Policy::kRandom;
  std::vector<InferenceMethod> methods{InferenceMethod::kUnik};
  int trials = 50;
  int max_measurements = 500;
  int every = 10;
  uint64_t seed = 7;
  int threads = 1;
  double comm_loss = 0.0;
  double comm_delay = 0.0;
  double travel_penalty = 0.0;
  double location_noise = 1.0;
  SensorModel sensor;                       // ground truth: --sensor, then the flags
  std::optional<SensorModel> agent_sensor;  // --agent-sensor
  std::vector<double> sweep;
  bool stop_at_recovery = false;
  double declare_delta = 0.05;
  int declare_persist = 1;
  SupportRule support_rule = SupportRule::kProbability;
  double occupancy_prior = 0.02;
  int exact_max_targets = 2;
  RowRobustness robust{kRobustFalseAlarm, kRobustMiss};
  bool reliability = false;
  LookaheadNoise lookahead = LookaheadNoise::kDetectionOnly;
  SwapWeighting swap_weighting = SwapWeighting::kRadialGaussian;
  int shard_index = 0;
  int shard_count = 1;
  bool plot = true;
  std::string figure;
  std::string out;
  bool merge = false;
  std::vector<std::string> inputs;
  std::map<std::string, bool> given;  // flags set on the command line
  std::map<std::string, double> overrides;  // sensor flags, applied over --sensor
  DetectionNoiseShape sensor_shape = DetectionNoiseShape::kClipped;
  bool print_sensor = false;
  bool location_model = true;
  double tree_density_per_ha = 0.0;
  double terrain_amplitude_m = 0.0;
  AgentVisibility agent_visibility = AgentVisibility::kExact;
};

// A file of the package by its path in the source tree ("config/...",
// "scripts/..."): from the install space when this unik_sim runs from one
// (catkin puts scripts beside it in lib/unik_search and configuration in
// share/unik_search), else from the source tree it was built from.
std::string packageFile(const std::string& source_relative) {
  std::error_code error;
  const fs::path exe_dir = fs::read_symlink("/proc/self/exe", error).parent_path();
  if (!error) {
    const bool script = source_relative.rfind("scripts/", 0) == 0;
    const fs::path installed = script ? exe_dir / fs::path(source_relative).filename()
                                      : exe_dir / "../../share/unik_search" / source_relative;
    if (fs::exists(installed, error)) return installed.lexically_normal().string();
  }
  return std::string(UNIK_SOURCE_DIR) + "/" + source_relative;
}

const std::vector<std::string> kFigures = {"fig2a", "fig2b", "fig3a", "fig3b", "fig4a", "fig4b"};
const std::vector<std::string> kExtraFigures = {"regime"};

SensorModel readSensorFlag(const std::string& flag, const std::string& name_or_path) {
  std::string path;
  std::string error;
  if (!resolveSensorFile(name_or_path, packageFile("config/sensor"), &path, &error)) usageError(flag + ": " + error);
  SensorModel model;
  if (const std::string e = applySensorFile(path, &model); !e.empty()) usageError(flag + ": " + e);
  return model;
}

// The sensor flags over --sensor (whatever their order on the command line):
// --detection-* means targets and empty cells, as the YAML keys do.
void applySensorFlags(Options* o) {
  SensorModel& s = o->sensor;
  auto has = [&](const char* flag) { return o->overrides.count(flag) > 0; };
  if (has("--detection-coefficient")) {
    s.target_detection.coefficient = s.empty_detection.coefficient = o->overrides.at("--detection-coefficient");
  }
  if (has("--detection-exponent")) {
    s.target_detection.exponent = s.empty_detection.exponent = o->overrides.at("--detection-exponent");
  }
  if (has("--empty-detection-coefficient")) s.empty_detection.coefficient = o->overrides.at("--empty-detection-coefficient");
  if (has("--empty-detection-exponent")) s.empty_detection.exponent = o->overrides.at("--empty-detection-exponent");
  if (has("--fov-half-angle")) s.fov.half_angle_deg = o->overrides.at("--fov-half-angle");
  if (has("--fov-range")) s.fov.max_range_cells = o->overrides.at("--fov-range");
  // The world's detector alone: an --agent-sensor keeps its own (off).
  if (has("--confidence-gamma")) s.confidence_gamma = o->overrides.at("--confidence-gamma");
  if (has("--false-alarm-rate")) s.false_alarm_rate = o->overrides.at("--false-alarm-rate");
  if (o->given.count("--location-noise")) {
    s.location.radial_sigma_cells = o->location_noise;
  } else {
    o->location_noise = s.location.radial_sigma_cells;
  }
  s.noise_shape = o->sensor_shape;
  if (o->agent_sensor) o->agent_sensor->noise_shape = o->sensor_shape;  // unused by filters; kept alike
  if (const std::string e = s.validate(); !e.empty()) usageError("sensor: " + e);
}

Options parseArgs(int argc, char** argv) {
  Options o;
  std::vector<std::string> args(argv + 1, argv + argc);
  size_t i = 0;
  if (!args.empty() && args[0] == "merge") {
    o.merge = true;
    i = 1;
  }
  auto value = [&](const std::string& flag) -> std::string {
    if (i + 1 >= args.size()) usageError(flag + " needs a value");
    return args[++i];
  };
  for (; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (!o.merge || a.rfind("--", 0) == 0) o.given[a] = true;
    if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      std::exit(0);
    } else if (a == "--grid") {
      const std::string v = value(a);
      if (!parseGridSize(v, &o.grid.width, &o.grid.height)) usageError("--grid: '" + v + "' is not WxH with W, H >= 1");
      if (!o.grid.validate().empty()) usageError("--grid: " + o.grid.validate());
    } else if (a == "--cell-size") {
      o.grid.cell_size_m = parseReal(a, value(a), 1e-3, 1e6);
    } else if (a == "--targets") {
      o.targets = static_cast<int>(parseInteger(a, value(a), 0, 1 << 20));
    } else if (a == "--agents") {
      o.agents = static_cast<int>(parseInteger(a, value(a), 1, 1024));
    } else if (a == "--policy") {
      const std::string v = value(a);
      if (!parsePolicy(v, &o.policy)) usageError("--policy: '" + v + "' is not random or ts");
    } else if (a == "--inference") {
      o.methods.clear();
      for (const std::string& name : splitList(value(a))) {
        InferenceMethod m;
        if (!parseInferenceMethod(name, &m)) usageError("--inference: '" + name + "' is not one of " + inferenceMethodNames());
        if (std::find(o.methods.begin(), o.methods.end(), m) != o.methods.end()) {
          usageError("--inference: '" + name + "' listed twice");
        }
        o.methods.push_back(m);
      }
    } else if (a == "--trials") {
      o.trials = static_cast<int>(parseInteger(a, value(a), 1, 1000000));
    } else if (a == "--max-measurements") {
      o.max_measurements = static_cast<int>(parseInteger(a, value(a), 1, 100000000));
    } else if (a == "--every") {
      o.every = static_cast<int>(parseInteger(a, value(a), 1, 100000000));
    } else if (a == "--seed") {
      o.seed = static_cast<uint64_t>(parseInteger(a, value(a), 0, (1LL << 62)));
    } else if (a == "--threads") {
      o.threads = static_cast<int>(parseInteger(a, value(a), 1, 256));
    } else if (a == "--comm-loss") {
      o.comm_loss = parseReal(a, value(a), 0.0, 1.0);
    } else if (a == "--comm-delay") {
      o.comm_delay = parseReal(a, value(a), 0.0, 1e6);
    } else if (a == "--travel-penalty") {
      o.travel_penalty = parseReal(a, value(a), 0.0, 1e6);
    } else if (a == "--location-noise") {
      o.location_noise = parseReal(a, value(a), 0.0, 100.0);
    } else if (a == "--sensor") {
      o.sensor = readSensorFlag(a, value(a));
    } else if (a == "--agent-sensor") {
      o.agent_sensor = readSensorFlag(a, value(a));
    } else if (a == "--detection-coefficient" || a == "--empty-detection-coefficient") {
      o.overrides[a] = parseReal(a, value(a), 1e-12, 1e6);
    } else if (a == "--detection-exponent" || a == "--empty-detection-exponent") {
      o.overrides[a] = parseReal(a, value(a), 0.0, 16.0);
    } else if (a == "--fov-half-angle") {
      o.overrides[a] = parseReal(a, value(a), 1e-3, 180.0);
    } else if (a == "--fov-range") {
      o.overrides[a] = parseReal(a, value(a), 1e-3, 1000.0);
    } else if (a == "--confidence-gamma") {
      o.overrides[a] = parseReal(a, value(a), 1e-3, 1e3);
    } else if (a == "--false-alarm-rate") {
      o.overrides[a] = parseReal(a, value(a), 0.0, 1.0);
    } else if (a == "--trees") {
      o.tree_density_per_ha = parseReal(a, value(a), 0.0, kMaxTreeDensityPerHa);
    } else if (a == "--terrain") {
      const std::string v = value(a);
      o.terrain_amplitude_m = parseReal(a, v, 0.0, kMaxTerrainAmplitudeM);
      if (!(2.0 * o.terrain_amplitude_m < kDefaultMountHeightM)) {
        usageError(a + ": " + v + " m is not below half the camera's height (" + std::to_string(kDefaultMountHeightM).substr(0, 3) +
                   " m): the camera must see over every crest");
      }
    } else if (a == "--agent-visibility") {
      const std::string v = value(a);
      if (!parseAgentVisibility(v, &o.agent_visibility)) usageError("--agent-visibility: '" + v + "' is not exact or blind");
    } else if (a == "--detection-noise") {
      const std::string v = value(a);
      if (!parseDetectionNoiseShape(v, &o.sensor_shape)) usageError("--detection-noise: '" + v + "' is not clipped or truncated");
    } else if (a == "--sweep-location-noise") {
      o.sweep.clear();
      for (const std::string& v : splitList(value(a))) o.sweep.push_back(parseReal(a, v, 0.0, 100.0));
    } else if (a == "--support-rule") {
      const std::string v = value(a);
      if (!parseSupportRule(v, &o.support_rule)) usageError("--support-rule: '" + v + "' is not probability or max_half");
    } else if (a == "--occupancy-prior") {
      o.occupancy_prior = parseReal(a, value(a), 1e-9, 1.0 - 1e-9);
    } else if (a == "--exact-max-targets") {
      o.exact_max_targets = static_cast<int>(parseInteger(a, value(a), 1, 4));
    } else if (a == "--robust-false-alarm") {
      o.robust.false_alarm = parseReal(a, value(a), 0.0, 0.5);
    } else if (a == "--robust-miss") {
      o.robust.miss = parseReal(a, value(a), 0.0, 0.5);
    } else if (a == "--reliability") {
      o.reliability = true;
    } else if (a == "--stop-at-recovery") {
      o.stop_at_recovery = true;
    } else if (a == "--declare-delta") {
      const std::string v = value(a);
      o.declare_delta = parseReal(a, v, 0.0, 0.5);
      if (!(o.declare_delta > 0.0 && o.declare_delta < 0.5)) usageError(a + ": " + v + " is outside (0, 0.5)");
    } else if (a == "--declare-persist") {
      o.declare_persist = static_cast<int>(parseInteger(a, value(a), 1, 100000));
    } else if (a == "--lookahead") {
      const std::string v = value(a);
      if (!parseLookaheadNoise(v, &o.lookahead)) usageError("--lookahead: '" + v + "' is not detection_only or sample_detections");
    } else if (a == "--swap-weighting") {
      const std::string v = value(a);
      if (!parseSwapWeighting(v, &o.swap_weighting)) usageError("--swap-weighting: '" + v + "' is not radial_gaussian or uniform");
    } else if (a == "--location-model") {
      const std::string v = value(a);
      if (v != "on" && v != "off") usageError("--location-model: '" + v + "' is not on or off");
      o.location_model = v == "on";
    } else if (a == "--shard") {
      const std::string v = value(a);
      const auto slash = v.find('/');
      if (slash == std::string::npos) usageError("--shard: '" + v + "' is not I/N");
      o.shard_index = static_cast<int>(parseInteger(a, v.substr(0, slash), 0, 1 << 20));
      o.shard_count = static_cast<int>(parseInteger(a, v.substr(slash + 1), 1, 1 << 20));
      if (o.shard_index >= o.shard_count) usageError("--shard: index " + v + " must be < N (0-based)");
    } else if (a == "--no-plot") {
      o.plot = false;
    } else if (a == "--print-sensor") {
      o.print_sensor = true;
    } else if (a == "--figure") {
      o.figure = value(a);
      if (o.figure != "all" && std::find(kFigures.begin(), kFigures.end(), o.figure) == kFigures.end() &&
          std::find(kExtraFigures.begin(), kExtraFigures.end(), o.figure) == kExtraFigures.end()) {
        usageError("--figure: '" + o.figure + "' is not one of fig2a fig2b fig3a fig3b fig4a fig4b regime all");
      }
    } else if (a == "--out") {
      o.out = value(a);
    } else if (o.merge && a.rfind("--", 0) != 0) {
      o.inputs.push_back(a);
    } else {
      usageError("unknown argument '" + a + "'");
    }
  }
  if (o.out.empty() && !o.print_sensor) usageError("--out is required");
  if (o.merge && o.inputs.empty()) usageError("merge needs at least one shard CSV");
  if (o.merge && o.figure == "all") usageError("merge takes one --figure at a time");
  if (!o.merge && o.figure.empty() && o.targets > o.grid.cellCount()) {
    usageError("--targets: " + std::to_string(o.targets) + " targets do not fit on " +
               std::to_string(o.grid.cellCount()) + " cells");
  }
  if (!o.figure.empty() && !o.merge) {
    for (const char* conflicting : {"--grid", "--targets", "--agents", "--policy", "--inference",
                                    "--max-measurements", "--sweep-location-noise", "--stop-at-recovery"}) {
      // The regime map's T may be cut (tests, runtime estimates).
      const bool allowed = o.figure == "regime" && std::string(conflicting) == "--max-measurements";
      if (o.given.count(conflicting) && !allowed) {
        usageError(std::string(conflicting) + " cannot be combined with --figure (figures fix it)");
      }
    }
  }
  if (o.given.count("--agent-visibility") && !o.given.count("--trees") && !o.given.count("--terrain")) {
    usageError("--agent-visibility needs --trees or --terrain (in an open field every row is fully seen)");
  }
  if (!o.figure.empty() && !o.merge) {
    for (const char* conflicting : {"--trees", "--terrain", "--agent-visibility"}) {
      if (o.given.count(conflicting)) usageError(std::string(conflicting) + " cannot be combined with --figure (figures are of the open field)");
    }
  }
  if (o.reliability) {
    for (const char* conflicting : {"--figure", "--targets", "--agents", "--policy", "--inference",
                                    "--sweep-location-noise", "--stop-at-recovery", "--shard", "--trees",
                                    "--terrain", "--agent-visibility"}) {
      if (o.given.count(conflicting)) {
        usageError(std::string(conflicting) + " cannot be combined with --reliability (worlds come from the prior, random actions)");
      }
    }
    if (o.merge) usageError("--reliability cannot be combined with merge");
  }
  if (o.figure == "regime" && !o.merge) {
    for (const char* fixed : {"--sensor", "--agent-sensor", "--detection-coefficient", "--detection-exponent",
                              "--empty-detection-coefficient", "--empty-detection-exponent", "--fov-half-angle",
                              "--fov-range", "--location-noise", "--confidence-gamma", "--false-alarm-rate"}) {
      if (o.given.count(fixed)) usageError(std::string(fixed) + " cannot be combined with --figure regime (it sweeps the sensor)");
    }
  }
  if (std::find(o.methods.begin(), o.methods.end(), InferenceMethod::kExact) != o.methods.end() && !o.merge) {
    if (o.policy != Policy::kRandom) usageError("--inference exact: the exact posterior has no Thompson planner; use --policy random");
    ExactPosteriorParams exact;
    exact.max_targets = o.exact_max_targets;
    if (const std::string e = exactPosteriorFits(o.grid, exact); !e.empty()) usageError("--inference exact: " + e);
  }
  if (!o.sweep.empty() && o.figure.empty() && o.given.count("--location-noise")) {
    usageError("--location-noise and --sweep-location-noise exclude each other");
  }
  applySensorFlags(&o);
  return o;
}

ExperimentSetting baseSetting(const Options& o) {
  ExperimentSetting s;
  s.grid = o.grid;
  s.targets = o.targets;
  s.policy = o.policy;
  s.methods = o.methods;
  s.team.agents = o.agents;
  s.team.comm_loss = o.comm_loss;
  s.team.comm_delay = o.comm_delay;
  s.team.max_measurements = o.max_measurements;
  s.team.stop_at_recovery = o.stop_at_recovery;
  s.team.declare_delta = o.declare_delta;
  s.team.declare_persist = o.declare_persist;
  s.method_params.planning.travel_penalty = o.travel_penalty;
  s.method_params.occupancy.prior_probability = o.occupancy_prior;
  s.method_params.occupancy.support_rule = o.support_rule;
  s.method_params.exact.max_targets = o.exact_max_targets;
  s.method_params.robust = o.robust;
  s.method_params.ts_unik.lookahead = o.lookahead;
  s.method_params.unik.swap_weighting = o.swap_weighting;
  s.method_params.unik.model_location = o.location_model;
  s.method_params.unik.keep_square_root = keepSquareRootByDefault(o.grid);
  s.tree_density_per_ha = o.tree_density_per_ha;
  s.terrain_amplitude_m = o.terrain_amplitude_m;
  s.agent_visibility = o.agent_visibility;
  return s;
}

// The ground truth and the agents' model of it: the agents model the true
// sensor (UnIK's field and swap weights its r_u, every filter its sigma^2(l),
// the planners its field of view) unless --agent-sensor names another.
void setSensors(ExperimentSetting* s, const SensorModel& truth, const std::optional<SensorModel>& agent) {
  s->sensor = truth;
  s->method_params = methodParamsForSensor(agent ? *agent : truth, s->method_params);
}

// The ground-truth sensor of the options with r_u set (sweeps and figures).
void setLocationNoise(ExperimentSetting* s, double r_u, const Options& o) {
  SensorModel truth = o.sensor;
  truth.location.radial_sigma_cells = r_u;
  setSensors(s, truth, o.agent_sensor);
}

// What every figure shares: 50 trials unless --trials, the run options, and
// the paper's 16x16 grid.
ExperimentSetting figureBase(const Options& o, ExperimentSpec* spec) {
  spec->trials = o.given.count("--trials") ? o.trials : 50;
  spec->seed = o.seed;
  spec->threads = o.threads;
  spec->shard_index = o.shard_index;
  spec->shard_count = o.shard_count;
  Options base = o;
  base.grid = GridGeometry{16, 16, o.grid.cell_size_m};
  return baseSetting(base);
}

// The paper's settings (Results.tex); where the paper is silent the choice is
// named in docs/results.md.
ExperimentSpec figureSpec(const std::string& figure, const Options& o) {
  ExperimentSpec spec;
  ExperimentSetting s = figureBase(o, &spec);
  setLocationNoise(&s, o.location_noise, o);
  // The paper's methods, then the occupancy filter as an extra curve (issue 10);
  // the published figures' set, not every registered method.
  const std::vector<InferenceMethod> all4 = {InferenceMethod::kUnik, InferenceMethod::kNats, InferenceMethod::kLu,
                                             InferenceMethod::kOccupancy};
  if (figure == "fig2a" || figure == "fig2b") {
    spec.every = 10;
    s.policy = Policy::kRandom;
    s.methods = all4;
    s.team.agents = 1;
    s.team.max_measurements = 500;
    const std::vector<int> ks = figure == "fig2a" ? std::vector<int>{5} : std::vector<int>{1, 5, 10, 15, 20, 25};
    s.team.stop_at_recovery = figure == "fig2b";
    for (int k : ks) {
      s.targets = k;
      spec.settings.push_back(s);
    }
  } else if (figure == "fig3a" || figure == "fig3b") {
    spec.every = 10;
    // Thompson runs each method with its own planner (TS-UnIK, Occupancy-TS);
    // random actions feed both filters the same measurements.
    s.methods = {InferenceMethod::kUnik, InferenceMethod::kOccupancy};
    s.team.stop_at_recovery = true;
    const std::vector<int> js = figure == "fig3a" ? std::vector<int>{1, 2, 4, 8, 16} : std::vector<int>{2, 8};
    const std::vector<int> ks = figure == "fig3a" ? std::vector<int>{5} : std::vector<int>{1, 5, 10, 15};
    for (int k : ks) {
      for (int j : js) {
        for (Policy p : {Policy::kThompson, Policy::kRandom}) {
          s.targets = k;
          s.team.agents = j;
          s.policy = p;
          s.team.max_measurements = 1500;
          spec.settings.push_back(s);
        }
      }
    }
  } else if (figure == "fig4a") {
    spec.every = 5;
    s.policy = Policy::kThompson;
    s.methods = {InferenceMethod::kUnik, InferenceMethod::kNats, InferenceMethod::kOccupancy};
    s.targets = 1;
    s.team.agents = 1;
    s.team.max_measurements = 150;
    spec.settings.push_back(s);
  } else if (figure == "fig4b") {
    spec.every = 10;
    s.policy = Policy::kThompson;
    s.methods = {InferenceMethod::kUnik, InferenceMethod::kNats, InferenceMethod::kOccupancy};
    // The paper does not state k here; k = 5 as in Figs. 2a and 3a (docs/results.md:
    // k = 15, which its figure label may suggest, is recovered by neither
    // method in 500 measurements under our ground truth).
    s.targets = 5;
    s.team.max_measurements = 500;
    for (int j : {4, 8, 16}) {
      s.team.agents = j;
      spec.settings.push_back(s);
    }
  }
  return spec;
}

// One column of the regime map: a ground-truth sensor that the agents model exactly.
struct RegimeColumn {
  std::string label;  // the CSV's sensor column
  SensorModel sensor;
};

// The paper's sensor at each sigma^2 coefficient (l^2, targets and empty
// cells alike), then the calibrated detectors: the two camera input sizes
// with the camera world's +-44 deg field of view (config/sensor/camera.yaml)
// and the UE4 fit with the paper's field of view.
std::vector<RegimeColumn> regimeColumns(const Options& o) {
  std::vector<RegimeColumn> columns;
  for (double coefficient : {0.0025, 0.005, 0.01, 0.02, 0.04}) {
    RegimeColumn c;
    char label[32];
    std::snprintf(label, sizeof(label), "sigma2_%g", coefficient);
    c.label = label;
    c.sensor.target_detection.coefficient = c.sensor.empty_detection.coefficient = coefficient;
    columns.push_back(c);
  }
  const std::string config = packageFile("config") + "/";
  const std::vector<std::pair<std::string, std::vector<std::string>>> calibrated = {
      {"camera_1280x736", {"sensor/camera.yaml", "perception/detection_noise_camera_1280x736_44deg.yaml"}},
      {"camera_960x544", {"sensor/camera.yaml", "perception/detection_noise_camera_960x544_44deg.yaml"}},
      {"ue4_960x544", {"sensor/paper.yaml", "perception/detection_noise_ue4_960x544.yaml"}}};
  for (const auto& [label, files] : calibrated) {
    RegimeColumn c{label, {}};
    for (const std::string& file : files) {
      if (const std::string e = applySensorFile(config + file, &c.sensor); !e.empty()) {
        throw std::runtime_error("regime: " + e);
      }
    }
    columns.push_back(c);
  }
  for (RegimeColumn& c : columns) c.sensor.noise_shape = o.sensor_shape;
  return columns;
}

// Random actions, every method on the same measurements, T = 1500, each
// trial ending at the first measurement where every method has recovered.
ExperimentSpec regimeSpec(const Options& o) {
  ExperimentSpec spec;
  ExperimentSetting s = figureBase(o, &spec);
  s.policy = Policy::kRandom;
  // The published map's methods (issue 10's four), not every registered one:
  // a trial ends when all have recovered, so another would change its rows.
  s.methods = {InferenceMethod::kUnik, InferenceMethod::kNats, InferenceMethod::kLu, InferenceMethod::kOccupancy};
  s.team.agents = 1;
  s.team.max_measurements = o.given.count("--max-measurements") ? o.max_measurements : 1500;
  s.team.stop_at_recovery = true;
  spec.every = s.team.max_measurements;  // rows at the first recovery and the last measurement
  for (int k : {1, 5, 10}) {
    for (const RegimeColumn& column : regimeColumns(o)) {
      for (double r_u : {0.0, 0.5, 1.0, 1.5}) {
        SensorModel truth = column.sensor;
        truth.location.radial_sigma_cells = r_u;
        s.targets = k;
        setSensors(&s, truth, truth);
        s.sensor_label = column.label;
        s.location_noise_label = r_u;
        spec.settings.push_back(s);
      }
    }
  }
  return spec;
}

ExperimentSpec customSpec(const Options& o) {
  ExperimentSpec spec;
  spec.trials = o.trials;
  spec.every = o.every;
  spec.seed = o.seed;
  spec.threads = o.threads;
  spec.shard_index = o.shard_index;
  spec.shard_count = o.shard_count;
  ExperimentSetting s = baseSetting(o);
  setLocationNoise(&s, o.location_noise, o);
  if (o.sweep.empty()) {
    spec.settings.push_back(s);
  } else {
    for (double r_u : o.sweep) {
      setLocationNoise(&s, r_u, o);
      s.location_noise_label = r_u;
      spec.settings.push_back(s);
    }
  }
  return spec;
}

class ProgressBar {
 public:
  explicit ProgressBar(std::string label) : label_(std::move(label)), tty_(isatty(STDERR_FILENO)) {
    start_ = std::chrono::steady_clock::now();
  }
  void operator()(int done, int total) {
    const int percent = total > 0 ? 100 * done / total : 100;
    if (!tty_ && percent < last_percent_ + 10 && done != total) return;
    last_percent_ = percent;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const int width = 30;
    const int filled = total > 0 ? width * done / total : width;
    std::fprintf(stderr, "%s%s [%s%s] %d/%d units %3d%% %.0fs%s", tty_ ? "\r" : "", label_.c_str(),
                 std::string(filled, '#').c_str(), std::string(width - filled, '.').c_str(), done, total,
                 percent, elapsed, tty_ && done != total ? "" : "\n");
    std::fflush(stderr);
  }

 private:
  std::string label_;
  bool tty_;
  int last_percent_ = -100;
  std::chrono::steady_clock::time_point start_;
};

// Writes via a temporary file so a failed run leaves nothing half-written.
void writeCsvFile(const fs::path& path, const std::vector<CsvRow>& rows) {
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
    writeCsv(out, rows);
    if (!out) throw std::runtime_error("error writing " + tmp.string());
  }
  fs::rename(tmp, path);
}

int plot(const std::string& figure, const fs::path& csv, const fs::path& png) {
  const char* override_script = std::getenv("UNIK_PLOT_SCRIPT");
  const std::string script = override_script ? override_script : packageFile("scripts/plot_figures.py");
  const std::string command = "/usr/bin/python3 '" + script + "' " + figure + " '" + csv.string() + "' '" + png.string() + "'";
  const int status = std::system(command.c_str());
  if (status != 0) {
    std::cerr << "unik_sim: plotting " << figure << " failed (" << command << "); the CSV is in " << csv << "\n";
    return 1;
  }
  // The regime map is one PNG per k, named by the script (it lists them).
  if (figure != "regime") std::cerr << "unik_sim: wrote " << png.string() << "\n";
  return 0;
}

int runFigure(const std::string& figure, const Options& o) {
  const ExperimentSpec spec = figure == "regime" ? regimeSpec(o) : figureSpec(figure, o);
  ProgressBar bar(figure);
  const std::vector<CsvRow> rows = runExperiment(spec, std::ref(bar));
  const fs::path dir(o.out);
  const bool sharded = o.shard_count > 1;
  const fs::path csv = sharded ? dir / (figure + ".shard" + std::to_string(o.shard_index) + "of" +
                                         std::to_string(o.shard_count) + ".csv")
                               : dir / (figure + ".csv");
  writeCsvFile(csv, rows);
  std::cerr << "unik_sim: wrote " << csv.string() << " (" << rows.size() << " rows)\n";
  if (sharded || !o.plot) return 0;
  return plot(figure, csv, dir / (figure + ".png"));
}

int runReliability(const Options& o) {
  ExperimentSetting s = baseSetting(o);
  setLocationNoise(&s, o.location_noise, o);
  ReliabilitySpec spec;
  spec.grid = o.grid;
  spec.sensor = s.sensor;
  spec.filter = s.method_params.occupancy;
  spec.trials = o.trials;
  spec.max_measurements = o.max_measurements;
  spec.seed = o.seed;
  const std::vector<ReliabilityBin> bins = occupancyReliability(spec);
  const fs::path path(o.out);
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  {
    std::ofstream out(path);
    if (!out) throw std::runtime_error("cannot write " + path.string());
    writeReliabilityCsv(out, bins);
  }
  std::cerr << "unik_sim: wrote " << path.string() << "\n";
  if (!o.plot) return 0;
  const std::string png = fs::path(path).replace_extension(".png").string();
  const std::string command = "/usr/bin/python3 '" + packageFile("scripts/plot_reliability.py") + "' '" +
                              path.string() + "' '" + png + "'";
  if (std::system(command.c_str()) != 0) {
    std::cerr << "unik_sim: plotting failed (" << command << ")\n";
    return 1;
  }
  std::cerr << "unik_sim: wrote " << png << "\n";
  return 0;
}

int runMerge(const Options& o) {
  std::vector<std::vector<CsvRow>> shards;
  for (const std::string& input : o.inputs) {
    std::ifstream in(input);
    if (!in) {
      std::cerr << "unik_sim merge: cannot read " << input << "\n";
      return 1;
    }
    std::vector<CsvRow> rows;
    std::string error;
    if (!readCsv(in, &rows, &error)) {
      std::cerr << "unik_sim merge: " << input << ": " << error << "\n";
      return 1;
    }
    shards.push_back(std::move(rows));
  }
  std::vector<CsvRow> merged;
  std::string error;
  if (!mergeRows(std::move(shards), &merged, &error)) {
    std::cerr << "unik_sim merge: " << error << "\n";
    return 1;
  }
  if (o.figure.empty()) {
    writeCsvFile(o.out, merged);
    std::cerr << "unik_sim: wrote " << o.out << " (" << merged.size() << " rows)\n";
    return 0;
  }
  const fs::path csv = fs::path(o.out) / (o.figure + ".csv");
  writeCsvFile(csv, merged);
  std::cerr << "unik_sim: wrote " << csv.string() << " (" << merged.size() << " rows)\n";
  return o.plot ? plot(o.figure, csv, fs::path(o.out) / (o.figure + ".png")) : 0;
}

}  // namespace

// One line per sensor, the keys of the sensor files (for checking what the flags made of them).
void printSensor(const char* who, const SensorModel& m) {
  std::printf("%s: fov_half_angle_deg %.9g max_range_cells %.9g detection_coefficient %.9g detection_exponent %.9g "
              "empty_detection_coefficient %.9g empty_detection_exponent %.9g location_sigma_cells %.9g "
              "detection_noise %s confidence_gamma %.9g false_alarm_rate %.9g\n",
              who, m.fov.half_angle_deg, m.fov.max_range_cells, m.target_detection.coefficient,
              m.target_detection.exponent, m.empty_detection.coefficient, m.empty_detection.exponent,
              m.location.radial_sigma_cells, toString(m.noise_shape), m.confidence_gamma, m.false_alarm_rate);
}

int main(int argc, char** argv) {
  Options options;
  try {
    options = parseArgs(argc, argv);
  } catch (const UsageError& e) {
    std::cerr << "unik_sim: " << e.message << "\n\n" << kUsage;
    return 2;
  }
  try {
    if (options.print_sensor) {
      printSensor("truth", options.sensor);
      // The agents' model never holds the world's distortion or clutter (methodParamsForSensor).
      SensorModel agents = options.agent_sensor ? *options.agent_sensor : options.sensor;
      agents.confidence_gamma = SensorModel{}.confidence_gamma;
      agents.false_alarm_rate = SensorModel{}.false_alarm_rate;
      printSensor("agents", agents);
      return 0;
    }
    if (options.merge) return runMerge(options);
    if (options.reliability) return runReliability(options);
    if (options.figure == "all") {
      int status = 0;
      for (const std::string& f : kFigures) status |= runFigure(f, options);
      return status;
    }
    if (!options.figure.empty()) return runFigure(options.figure, options);
    const ExperimentSpec spec = customSpec(options);
    ProgressBar bar("unik_sim");
    const std::vector<CsvRow> rows = runExperiment(spec, std::ref(bar));
    writeCsvFile(options.out, rows);
    std::cerr << "unik_sim: wrote " << options.out << " (" << rows.size() << " rows)\n";
    if (!options.sweep.empty() && options.plot && options.shard_count == 1) {
      return plot("sweep", options.out, fs::path(options.out).replace_extension(".png"));
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "unik_sim: " << e.what() << "\n";
    return 1;
  }
}
