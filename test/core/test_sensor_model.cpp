// The ground-truth sensor model: sensor files (config/sensor, the detector
// calibrations), separate detection noise of targets and empty cells, the
// truncated noise option, the agents' model of the sensor, and unik_sim's
// sensor flags and regime figure.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "test_helpers.hpp"
#include "unik_search/core/experiment.hpp"
#include "unik_search/core/sensor_file.hpp"

namespace unik {
namespace {

namespace fs = std::filesystem;

std::string apply(const std::string& text, SensorModel* model) {
  std::istringstream in(text);
  return applySensorYaml(in, "test.yaml", model);
}

TEST(SensorFile, EveryShippedSensorAndCalibrationLoads) {
  int files = 0;
  for (const char* dir : {"/config/sensor", "/config/perception"}) {
    for (const auto& entry : fs::directory_iterator(std::string(UNIK_SOURCE_DIR) + dir)) {
      const std::string name = entry.path().filename().string();
      if (entry.path().extension() != ".yaml") continue;
      if (std::string(dir) == "/config/perception" && name.rfind("detection_noise_", 0) != 0) continue;
      SensorModel model;
      EXPECT_EQ(applySensorFile(entry.path().string(), &model), "") << name;
      EXPECT_EQ(model.validate(), "") << name;
      ++files;
    }
  }
  EXPECT_GE(files, 8);  // paper, precise, camera and five calibrations
}

TEST(SensorFile, PaperFileIsTheDefaultModel) {
  SensorModel model;
  model.fov.half_angle_deg = 10.0;  // the file must set it back
  ASSERT_EQ(applySensorFile(std::string(UNIK_SOURCE_DIR) + "/config/sensor/paper.yaml", &model), "");
  const SensorModel paper;
  EXPECT_EQ(model.fov.half_angle_deg, paper.fov.half_angle_deg);
  EXPECT_EQ(model.fov.max_range_cells, paper.fov.max_range_cells);
  EXPECT_EQ(model.target_detection.coefficient, 0.005);
  EXPECT_EQ(model.empty_detection.coefficient, 0.005);
  EXPECT_EQ(model.target_detection.exponent, 2.0);
  EXPECT_EQ(model.location.radial_sigma_cells, 1.0);
}

TEST(SensorFile, CalibrationSetsOnlyItsKeys) {
  SensorModel model;
  model.fov.half_angle_deg = 44.0;
  model.location.radial_sigma_cells = 0.5;
  ASSERT_EQ(apply("# a calibration\nsensor:\n  detection_coefficient: 1.5e-02  # comment\n"
                  "  detection_exponent: 3.0\n",
                  &model),
            "");
  EXPECT_EQ(model.fov.half_angle_deg, 44.0);
  EXPECT_EQ(model.location.radial_sigma_cells, 0.5);
  EXPECT_EQ(model.target_detection.coefficient, 0.015);
  EXPECT_EQ(model.target_detection.exponent, 3.0);
  // detection_* means both.
  EXPECT_EQ(model.empty_detection.coefficient, 0.015);
  EXPECT_EQ(model.empty_detection.exponent, 3.0);
  EXPECT_EQ(model.report_threshold, 0.0);
  ASSERT_EQ(apply("sensor:\n  report_threshold: 0.2  # YOLO's confidence threshold\n", &model), "");
  EXPECT_EQ(model.report_threshold, 0.2);
}

TEST(SensorFile, EmptyCellKeysWinWhateverTheLineOrder) {
  SensorModel model;
  ASSERT_EQ(apply("sensor:\n  empty_detection_coefficient: 1e-4\n  detection_coefficient: 0.02\n"
                  "  empty_detection_exponent: 1\n",
                  &model),
            "");
  EXPECT_EQ(model.target_detection.coefficient, 0.02);
  EXPECT_EQ(model.target_detection.exponent, 2.0);
  EXPECT_EQ(model.empty_detection.coefficient, 1e-4);
  EXPECT_EQ(model.empty_detection.exponent, 1.0);
}

TEST(SensorFile, BadFilesAreErrorsNamingFileLineAndKeyAndChangeNothing) {
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"sensor:\n  detection_coeficient: 0.1\n", "test.yaml:2: unknown key sensor/detection_coeficient"},
      {"sensor:\n  detection_coefficient: 0\n", "test.yaml:2: sensor/detection_coefficient = 0 must be > 0"},
      {"sensor:\n  detection_exponent: -1\n", "sensor/detection_exponent = -1 must be >= 0"},
      {"sensor:\n  empty_detection_coefficient: -2\n", "sensor/empty_detection_coefficient = -2 must be > 0"},
      {"sensor:\n  fov_half_angle_deg: 200\n", "sensor/fov_half_angle_deg = 200 must be in (0, 180]"},
      {"sensor:\n  location_sigma_cells: -0.5\n", "sensor/location_sigma_cells = -0.5 must be >= 0"},
      {"sensor:\n  report_threshold: 1.0\n", "sensor/report_threshold = 1.0 must be in [0, 1)"},
      {"sensor:\n  max_range_cells: five\n", "test.yaml:2: sensor/max_range_cells: 'five' is not a finite number"},
      {"sensor:\n  max_range_cells: nan\n", "'nan' is not a finite number"},
      {"sensor:\n  max_range_cells:\n", "'' is not a finite number"},
      {"sensor:\n  max_range_cells: 5\n  max_range_cells: 4\n", "test.yaml:3: sensor/max_range_cells is given twice"},
      {"grid:\n  width: 4\n", "test.yaml:1: unknown group 'grid'"},
      {"  detection_exponent: 2\n", "'detection_exponent' is outside the 'sensor:' group"},
      {"sensor:\n  just words\n", "test.yaml:2: 'just words' is not 'key: value'"},
      {"# nothing\n", "test.yaml: no 'sensor:' group"},
  };
  for (const auto& [text, expected] : bad) {
    SensorModel model;
    model.fov.half_angle_deg = 30.0;
    const std::string error = apply(text, &model);
    EXPECT_NE(error.find(expected), std::string::npos) << "file:\n" << text << "error: " << error;
    EXPECT_EQ(model.fov.half_angle_deg, 30.0) << text;
    EXPECT_EQ(model.target_detection.coefficient, 0.005) << text;
  }
  SensorModel model;
  EXPECT_NE(applySensorFile("/nonexistent/sensor.yaml", &model).find("cannot open sensor file '/nonexistent/sensor.yaml'"),
            std::string::npos);
}

// The agents' filters and planners follow the sensor they are given.
TEST(SensorModel, MethodParamsFollowTheAgentSensor) {
  SensorModel agent;
  agent.fov = {44.0, 4.0};
  agent.target_detection = {0.02, 3.0};
  agent.empty_detection = {1e-4, 1.0};
  agent.location.radial_sigma_cells = 0.5;
  MethodParams base;
  base.unik.swap_weighting = SwapWeighting::kUniform;  // not the sensor's: kept
  const MethodParams p = methodParamsForSensor(agent, base);
  EXPECT_EQ(p.fov.half_angle_deg, 44.0);
  EXPECT_EQ(p.fov.max_range_cells, 4.0);
  EXPECT_EQ(p.unik.detection.coefficient, 0.02);
  EXPECT_EQ(p.unik.detection.exponent, 3.0);
  EXPECT_EQ(p.nats.detection.coefficient, 0.02);
  EXPECT_EQ(p.unik.field_radial_cells, 0.5);
  EXPECT_EQ(p.unik.swap_radial_sigma_cells, 0.5);
  EXPECT_EQ(luParams(p.unik).constant_variance, base.unik.constant_variance);
  EXPECT_EQ(p.unik.swap_weighting, SwapWeighting::kUniform);
  EXPECT_EQ(p.validate(), "");
}

struct Sample {
  double mean = 0.0;
  double variance = 0.0;
  int n = 0;
};

Sample stats(const std::vector<double>& v) {
  Sample s;
  s.n = static_cast<int>(v.size());
  for (double x : v) s.mean += x;
  s.mean /= s.n;
  for (double x : v) s.variance += (x - s.mean) * (x - s.mean);
  s.variance /= s.n - 1;
  return s;
}

// One action seen many times with r_u = 0 (the target lands in its own
// cell): each row's deviation from its label divided by its model's sigma(l)
// is half-normal(1) (mean sqrt(2/pi), variance 1 - 2/pi, median 0.6745) for
// empty cells under the empty model and for the target under the target model.
TEST(SensorModel, TargetsAndEmptyCellsDrawTheirOwnDetectionNoise) {
  const GridGeometry grid{8, 8, 15.0};
  const SensingAction action{grid.index(1, 4), Heading::kEast};
  const int target_cell = grid.index(3, 4);  // 2 cells ahead
  SensorModel model;
  model.target_detection = {0.02, 2.0};  // sigma 0.283 at 2 cells: clipped with p < 1e-3
  model.empty_detection = {0.001, 1.0};  // sigma 0.03 to 0.07: never clipped
  model.location.radial_sigma_cells = 0.0;
  const SimulatedSensor sensor(World::fromTargets(grid, {target_cell}), model);
  Rng rng(17);
  std::vector<double> target_z, empty_z;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const Measurement m = sensor.sense(action, 0, static_cast<uint64_t>(i), rng);
    for (size_t q = 0; q < m.cells.size(); ++q) {
      const bool target = m.cells[q] == target_cell;
      const double sigma = std::sqrt((target ? model.target_detection : model.empty_detection).variance(m.ranges[q]));
      (target ? target_z : empty_z).push_back((target ? 1.0 - m.y[q] : m.y[q]) / sigma);
    }
  }
  ASSERT_EQ(static_cast<int>(target_z.size()), n);
  ASSERT_GT(empty_z.size(), 10u * n);
  const double mean = std::sqrt(2.0 / M_PI), variance = 1.0 - 2.0 / M_PI;
  for (const auto* z : {&target_z, &empty_z}) {
    const Sample s = stats(*z);
    const char* who = z == &target_z ? "target" : "empty";
    EXPECT_NEAR(s.mean, mean, 5.0 * std::sqrt(variance / s.n)) << who;
    EXPECT_NEAR(s.variance, variance, 0.03 * variance) << who;
    const double below = static_cast<double>(std::count_if(z->begin(), z->end(), [](double v) {
                           return v < 0.6744897501960817;
                         })) / s.n;
    EXPECT_NEAR(below, 0.5, 5.0 * std::sqrt(0.25 / s.n)) << who;
  }
  // (Drawn with the targets' sigma, empty cells' z would be 4 to 9 times larger.)
}

// Below the report threshold the detector says nothing: y = 0 with the
// probability of the one-sided noise reaching below c (targets: |n| > 1 - c,
// erfc((1 - c) / (sigma sqrt 2)); empty cells: |n| < c, erf(c / (sigma sqrt 2))).
TEST(SensorModel, ReadingsBelowTheReportThresholdAreReportedAsZero) {
  const GridGeometry grid{8, 8, 15.0};
  const SensingAction action{grid.index(1, 4), Heading::kEast};
  const int target_cell = grid.index(4, 4);  // 3 cells ahead
  SensorModel model;
  model.target_detection = {0.05, 2.0};  // sigma 0.67 at 3 cells
  model.empty_detection = {0.01, 0.0};   // sigma 0.1
  model.location.radial_sigma_cells = 0.0;
  model.report_threshold = 0.2;
  const SimulatedSensor sensor(World::fromTargets(grid, {target_cell}), model);
  Rng rng(5);
  long long target_rows = 0, target_zeros = 0, empty_rows = 0, empty_zeros = 0, between = 0;
  for (int i = 0; i < 20000; ++i) {
    const Measurement m = sensor.sense(action, 0, static_cast<uint64_t>(i), rng);
    for (size_t q = 0; q < m.cells.size(); ++q) {
      if (m.y[q] > 0.0 && m.y[q] < 0.2) ++between;
      const bool target = m.cells[q] == target_cell;  // empty rows: one sigma at every range
      (target ? target_rows : empty_rows) += 1;
      (target ? target_zeros : empty_zeros) += m.y[q] == 0.0;
    }
  }
  EXPECT_EQ(between, 0);
  const double p_target = std::erfc(0.8 / (std::sqrt(0.45) * std::sqrt(2.0)));
  const double p_empty = std::erf(0.2 / (0.1 * std::sqrt(2.0)));
  const double f_target = double(target_zeros) / target_rows, f_empty = double(empty_zeros) / empty_rows;
  EXPECT_NEAR(f_target, p_target, 5.0 * std::sqrt(p_target * (1 - p_target) / target_rows));
  EXPECT_NEAR(f_empty, p_empty, 5.0 * std::sqrt(p_empty * (1 - p_empty) / empty_rows));
  model.report_threshold = -0.1;
  EXPECT_NE(model.validate().find("report threshold"), std::string::npos);
}

TEST(SensorModel, InvalidModelIsRejected) {
  SensorModel model;
  model.empty_detection.coefficient = -1.0;
  EXPECT_NE(model.validate().find("empty detection"), std::string::npos);
  EXPECT_THROW(SimulatedSensor(World::fromTargets(GridGeometry{4, 4, 1.0}, {}), model), std::invalid_argument);
}

// Mean of |n| ~ half-normal(sigma) truncated to [0, 1], by the midpoint rule.
double numericTruncatedMean(double sigma) {
  double mass = 0.0, moment = 0.0;
  const int steps = 200000;
  for (int i = 0; i < steps; ++i) {
    const double x = (i + 0.5) / steps;
    const double density = std::exp(-0.5 * x * x / (sigma * sigma));
    mass += density;
    moment += x * density;
  }
  return moment / mass;
}

TEST(TruncatedNoise, MeanFormulaMatchesQuadrature) {
  for (double sigma : {0.05, 0.3, 0.9, 1.0, 2.0, 10.0}) {
    EXPECT_NEAR(truncatedHalfNormalMean(sigma), numericTruncatedMean(sigma), 1e-8) << sigma;
  }
  EXPECT_NEAR(truncatedHalfNormalMean(1e3), 0.5, 1e-6);  // nearly uniform on [0, 1]
}

// Both rejection branches (sigma < 1 and >= 1): y stays in [0, 1], no point
// mass at the bounds, and the mean deviation is the truncated half-normal's.
TEST(TruncatedNoise, StaysInTheUnitIntervalWithTheTruncatedMean) {
  Rng rng(23);
  const int n = 100000;
  for (const DetectionNoiseModel& model : {DetectionNoiseModel{0.05, 2.0}, DetectionNoiseModel{0.5, 2.0}}) {
    const double range = 3.0;
    const double sigma = std::sqrt(model.variance(range));  // 0.67 and 2.12
    for (double xi : {0.0, 1.0}) {
      std::vector<double> deviation;
      int at_bounds = 0;
      for (int i = 0; i < n; ++i) {
        const double y = noisyDetection(xi, range, model, rng, DetectionNoiseShape::kTruncated);
        ASSERT_GE(y, 0.0);
        ASSERT_LE(y, 1.0);
        at_bounds += y == 0.0 || y == 1.0;
        deviation.push_back(xi > 0.5 ? 1.0 - y : y);
      }
      EXPECT_EQ(at_bounds, 0) << "sigma " << sigma;
      const Sample s = stats(deviation);
      EXPECT_NEAR(s.mean, truncatedHalfNormalMean(sigma), 5.0 * std::sqrt(s.variance / n)) << "sigma " << sigma;
    }
    // Clipping instead piles P(|n| > 1) = erfc(1 / (sigma sqrt 2)) at the bound.
    int clipped = 0;
    for (int i = 0; i < n; ++i) clipped += noisyDetection(1.0, range, model, rng) == 0.0;
    const double p = std::erfc(1.0 / (sigma * std::sqrt(2.0)));
    EXPECT_NEAR(static_cast<double>(clipped) / n, p, 5.0 * std::sqrt(p * (1 - p) / n) + 1e-9) << "sigma " << sigma;
  }
}

TEST(TruncatedNoise, ParsesTheShapeNames) {
  DetectionNoiseShape shape = DetectionNoiseShape::kClipped;
  EXPECT_TRUE(parseDetectionNoiseShape("truncated", &shape));
  EXPECT_EQ(shape, DetectionNoiseShape::kTruncated);
  EXPECT_STREQ(toString(shape), "truncated");
  EXPECT_FALSE(parseDetectionNoiseShape("clip", &shape));
}

class UnikSimSensor : public test::ToolTest {
 protected:
  UnikSimSensor() : ToolTest("unik_sim_sensor_test") {}
  int run(const std::string& args) { return runTool(UNIK_SIM_EXECUTABLE, args); }
  // The value after `key` on the line starting with `who:`.
  double printed(const std::string& who, const std::string& key) {
    std::istringstream lines(output_);
    for (std::string line; std::getline(lines, line);) {
      if (line.rfind(who + ":", 0) != 0) continue;
      std::istringstream words(line.substr(who.size() + 1));
      for (std::string word; words >> word;) {
        double value = NAN;
        if (word == key && words >> value) return value;
      }
    }
    ADD_FAILURE() << who << " " << key << " not in:\n" << output_;
    return NAN;
  }
  std::string config(const std::string& file) { return std::string(UNIK_SOURCE_DIR) + "/config/" + file; }
};

TEST_F(UnikSimSensor, FlagsOverrideTheSensorFileAndTheAgentsFollow) {
  ASSERT_EQ(run("--print-sensor --sensor " + config("sensor/camera.yaml")), 0) << output_;
  EXPECT_EQ(printed("truth", "fov_half_angle_deg"), 44.0);
  EXPECT_EQ(printed("truth", "location_sigma_cells"), 0.5);
  EXPECT_EQ(printed("agents", "fov_half_angle_deg"), 44.0);
  // Flags after or before --sensor override it; --detection-* means both, --empty-* empty cells alone.
  ASSERT_EQ(run("--fov-half-angle 30 --sensor " + config("sensor/camera.yaml") +
                " --fov-range 4 --detection-coefficient 0.02 --detection-exponent 1.5"
                " --empty-detection-coefficient 0.001 --location-noise 0.25 --detection-noise truncated"
                " --print-sensor"),
            0)
      << output_;
  for (const char* who : {"truth", "agents"}) {
    EXPECT_EQ(printed(who, "fov_half_angle_deg"), 30.0);
    EXPECT_EQ(printed(who, "max_range_cells"), 4.0);
    EXPECT_EQ(printed(who, "detection_coefficient"), 0.02);
    EXPECT_EQ(printed(who, "detection_exponent"), 1.5);
    EXPECT_EQ(printed(who, "empty_detection_coefficient"), 0.001);
    EXPECT_EQ(printed(who, "empty_detection_exponent"), 1.5);
    EXPECT_EQ(printed(who, "location_sigma_cells"), 0.25);
  }
  EXPECT_NE(output_.find("truth: fov_half_angle_deg 30 "), std::string::npos);
  EXPECT_NE(output_.find("detection_noise truncated"), std::string::npos);
}

TEST_F(UnikSimSensor, AgentSensorIsItsOwnModel) {
  ASSERT_EQ(run("--print-sensor --sensor " + config("sensor/camera.yaml") + " --agent-sensor " +
                config("sensor/paper.yaml") + " --detection-coefficient 0.03"),
            0)
      << output_;
  EXPECT_EQ(printed("truth", "detection_coefficient"), 0.03);
  EXPECT_EQ(printed("truth", "fov_half_angle_deg"), 44.0);
  EXPECT_EQ(printed("agents", "detection_coefficient"), 0.005);
  EXPECT_EQ(printed("agents", "fov_half_angle_deg"), 45.0);
  EXPECT_EQ(printed("agents", "location_sigma_cells"), 1.0);
  // A mismatched model still runs an experiment.
  const std::string out = (dir_ / "mismatch.csv").string();
  ASSERT_EQ(run("--sensor " + config("sensor/camera.yaml") + " --agent-sensor " + config("sensor/paper.yaml") +
                " --inference unik,nats,lu --policy ts --trials 1 --max-measurements 10 --out " + out),
            0)
      << output_;
  EXPECT_TRUE(fs::exists(out));
}

// The world's clutter and confidence distortion reach the ground truth
// alone: the agents' model (with or without --agent-sensor) is not told.
TEST_F(UnikSimSensor, ClutterAndGammaAreTheWorldsAlone) {
  for (const std::string& agent : {std::string(), " --agent-sensor " + config("sensor/paper.yaml")}) {
    ASSERT_EQ(run("--print-sensor --sensor " + config("sensor/camera.yaml") +
                  " --false-alarm-rate 0.07 --confidence-gamma 2" + agent),
              0)
        << output_;
    EXPECT_EQ(printed("truth", "false_alarm_rate"), 0.07);
    EXPECT_EQ(printed("truth", "confidence_gamma"), 2.0);
    EXPECT_EQ(printed("agents", "false_alarm_rate"), 0.0);
    EXPECT_EQ(printed("agents", "confidence_gamma"), 1.0);
  }
  // They change the measurements: occupancy's recoveries under camera clutter differ.
  const std::string plain = (dir_ / "plain.csv").string(), clutter = (dir_ / "clutter.csv").string();
  const std::string common = "--sensor " + config("sensor/camera.yaml") +
                             " --inference occupancy,robust --trials 2 --max-measurements 200 --out ";
  ASSERT_EQ(run(common + plain), 0) << output_;
  ASSERT_EQ(run(common + clutter + " --false-alarm-rate 0.07"), 0) << output_;
  std::ifstream a(plain), b(clutter);
  const std::string text_a((std::istreambuf_iterator<char>(a)), {}), text_b((std::istreambuf_iterator<char>(b)), {});
  EXPECT_NE(text_a.find("robust,random"), std::string::npos);
  EXPECT_NE(text_a, text_b);
}

TEST_F(UnikSimSensor, BadSensorArgumentsAreUsageErrors) {
  const std::string bad_file = (dir_ / "bad.yaml").string();
  std::ofstream(bad_file) << "sensor:\n  detection_coeficient: 0.1\n";
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"--sensor " + bad_file, "unknown key sensor/detection_coeficient"},
      {"--agent-sensor /nonexistent.yaml", "cannot open sensor file '/nonexistent.yaml'"},
      {"--sensor lidar", "--sensor: 'lidar' is neither a sensor name (camera, paper, precise"},
      {"--detection-coefficient 0", "--detection-coefficient: 0 is outside"},
      {"--detection-noise clip", "--detection-noise: 'clip' is not clipped or truncated"},
      {"--fov-half-angle 190", "--fov-half-angle: 190 is outside"},
      {"--figure regime --location-noise 1", "--location-noise cannot be combined with --figure regime"},
      {"--figure regime --sensor " + config("sensor/paper.yaml"), "--sensor cannot be combined with --figure regime"},
      {"--confidence-gamma 0", "--confidence-gamma: 0 is outside"},
      {"--confidence-gamma nan", "--confidence-gamma: 'nan' is not a number"},
      {"--false-alarm-rate 1.5", "--false-alarm-rate: 1.5 is outside"},
      {"--false-alarm-rate -0.1", "--false-alarm-rate: -0.1 is outside"},
      {"--robust-miss 0.7", "--robust-miss: 0.7 is outside"},
      {"--robust-false-alarm x", "--robust-false-alarm: 'x' is not a number"},
      {"--figure regime --false-alarm-rate 0.07", "--false-alarm-rate cannot be combined with --figure regime"},
  };
  for (const auto& [args, message] : bad) {
    EXPECT_EQ(run(args + " --out " + (dir_ / "out").string()), 2) << args << "\n" << output_;
    EXPECT_NE(output_.find(message), std::string::npos) << args << "\n" << output_;
  }
}

// The regime map on a tiny budget: every (sensor, r_u, k, method, trial)
// has rows ending at the last measurement, first recoveries included.
TEST_F(UnikSimSensor, RegimeFigureWritesEveryCell) {
  ASSERT_EQ(run("--figure regime --trials 2 --max-measurements 40 --threads 2 --no-plot --out " + dir_.string()), 0)
      << output_;
  std::ifstream in(dir_ / "regime.csv");
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header,
            "inference,policy,agents,targets,trial,measurements,full_recovery,held_recovery,declared,location_noise,sensor");
  in.seekg(0);
  std::vector<CsvRow> rows;
  std::string error;
  ASSERT_TRUE(readCsv(in, &rows, &error)) << error;
  const std::set<std::string> sensors = {"sigma2_0.0025", "sigma2_0.005", "sigma2_0.01", "sigma2_0.02",
                                         "sigma2_0.04", "camera_1280x736", "camera_960x544", "ue4_960x544"};
  std::map<std::tuple<std::string, double, int, std::string, int>, int> last;  // cell -> last measurement
  for (const CsvRow& r : rows) {
    EXPECT_TRUE(sensors.count(r.sensor)) << r.sensor;
    EXPECT_EQ(r.policy, "random");
    EXPECT_EQ(r.agents, 1);
    EXPECT_LE(r.measurements, 40);
    int& m = last[{r.sensor, r.location_noise, r.targets, r.inference, r.trial}];
    m = std::max(m, r.measurements);
  }
  // 8 sensors x 4 r_u x 3 k x the published map's 4 methods (robust is not on it) x 2 trials.
  EXPECT_EQ(last.size(), 8u * 4 * 3 * 4 * 2);
  std::set<double> r_us;
  std::set<int> ks;
  for (const auto& [cell, m] : last) {
    r_us.insert(std::get<1>(cell));
    ks.insert(std::get<2>(cell));
  }
  EXPECT_EQ(r_us, (std::set<double>{0.0, 0.5, 1.0, 1.5}));
  EXPECT_EQ(ks, (std::set<int>{1, 5, 10}));
  // A shard pair merges to the same CSV.
  ASSERT_EQ(run("--figure regime --trials 2 --max-measurements 40 --shard 0/2 --no-plot --out " + dir_.string()), 0);
  ASSERT_EQ(run("--figure regime --trials 2 --max-measurements 40 --shard 1/2 --no-plot --out " + dir_.string()), 0);
  const fs::path merged = dir_ / "merged";
  ASSERT_EQ(run("merge --figure regime --no-plot --out " + merged.string() + " " +
                (dir_ / "regime.shard0of2.csv").string() + " " + (dir_ / "regime.shard1of2.csv").string()),
            0)
      << output_;
  std::ifstream a(dir_ / "regime.csv"), b(merged / "regime.csv");
  const std::string whole((std::istreambuf_iterator<char>(a)), {}), joined((std::istreambuf_iterator<char>(b)), {});
  EXPECT_EQ(whole, joined);
}

}  // namespace
}  // namespace unik

namespace unik {
namespace {

// Every tool names a sensor the same way: a name of config/sensor or a file.
TEST(ResolveSensorFile, ANameIsTheConfigFileAPathIsItselfAndAnythingElseListsTheNames) {
  const std::string dir = UNIK_SOURCE_DIR "/config/sensor";
  std::string path;
  std::string error;
  ASSERT_TRUE(resolveSensorFile("precise", dir, &path, &error)) << error;
  EXPECT_EQ(path, dir + "/precise.yaml");
  const std::string file = UNIK_SOURCE_DIR "/config/perception/detection_noise_camera_960x544.yaml";
  ASSERT_TRUE(resolveSensorFile(file, dir, &path, &error)) << error;
  EXPECT_EQ(path, file);
  EXPECT_FALSE(resolveSensorFile("lidar", dir, &path, &error));
  EXPECT_EQ(error, "'lidar' is neither a sensor name (camera, paper, precise: " + dir +
                       "/NAME.yaml) nor a sensor file");
  // A path is handed on as it is: opening it names what is wrong with it.
  ASSERT_TRUE(resolveSensorFile("no/such.yaml", dir, &path, &error));
  EXPECT_EQ(path, "no/such.yaml");
  // A name is never looked up as a file of the working directory.
  EXPECT_FALSE(resolveSensorFile("", dir, &path, &error));
}

}  // namespace
}  // namespace unik
