// The detection-noise fit: it recovers the model that generated the samples
// (drawn with the core's own noisyDetection and censored like a detector
// with a confidence threshold), and its YAML round-trips.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "unik_search/core/rng.hpp"
#include "unik_search/core/sensor.hpp"
#include "unik_search/perception/calibration.hpp"
#include "unik_search/perception/error.hpp"

namespace unik::perception {
namespace {

std::vector<CalibrationSample> simulate(const DetectionNoiseModel& truth, double threshold, int per_range, Rng& rng) {
  std::vector<CalibrationSample> samples;
  for (double l : {1.0, 1.41, 2.0, 2.24, 2.83, 3.0, 3.61, 4.0, 4.47, 5.0}) {
    for (int i = 0; i < per_range; ++i) {
      const bool target = i % 4 == 0;
      double y = noisyDetection(target ? 1.0 : 0.0, l, truth, rng);
      if (y < threshold) y = 0.0;  // the detector reports nothing below its threshold
      samples.push_back({l, target, y, "simulated"});
    }
  }
  return samples;
}

TEST(Calibration, RecoversTheGeneratingModel) {
  const double threshold = 0.2;
  for (const DetectionNoiseModel truth : {DetectionNoiseModel{0.005, 2.0}, DetectionNoiseModel{0.02, 3.0}}) {
    Rng rng(11);
    const NoiseFit fit = fitDetectionNoise(simulate(truth, threshold, 800, rng), threshold);
    // 8000 samples: the exponent comes within 0.15, sigma at 3 cells within 6%.
    EXPECT_NEAR(fit.model.exponent, truth.exponent, 0.15);
    EXPECT_NEAR(std::sqrt(fit.model.variance(3.0)), std::sqrt(truth.variance(3.0)),
                0.06 * std::sqrt(truth.variance(3.0)));
    EXPECT_EQ(fit.samples, 8000);
    EXPECT_EQ(fit.targets, 2000);
  }
}

TEST(Calibration, CensoredLikelihoodMatchesTheHalfNormal) {
  // A target read as 0 with threshold t: P = P(|n| > 1 - t) = erfc((1 - t) / (sigma sqrt 2)).
  const double sigma = 0.4, t = 0.2;
  EXPECT_NEAR(std::exp(sampleLogLikelihood({2.0, true, 0.0, ""}, sigma, t)), std::erfc(0.8 / (sigma * std::sqrt(2.0))),
              1e-12);
  // An empty cell read as 0: P(|n| < t).
  EXPECT_NEAR(std::exp(sampleLogLikelihood({2.0, false, 0.0, ""}, sigma, t)), std::erf(t / (sigma * std::sqrt(2.0))),
              1e-12);
  // A reported target at y: half-normal density of 1 - y.
  const double d = 0.3;
  EXPECT_NEAR(std::exp(sampleLogLikelihood({2.0, true, 1.0 - d, ""}, sigma, t)),
              2.0 / (sigma * std::sqrt(2.0 * M_PI)) * std::exp(-0.5 * d * d / (sigma * sigma)), 1e-12);
}

TEST(Calibration, BadSamplesAreRejected) {
  EXPECT_THROW(fitDetectionNoise({{1.0, true, 0.5, ""}}, 0.2), PerceptionError);
  EXPECT_THROW(fitDetectionNoise({{1.0, true, 0.5, ""}, {-1.0, false, 0.0, ""}}, 0.2), PerceptionError);
  EXPECT_THROW(fitDetectionNoise({{1.0, true, 1.5, ""}, {2.0, false, 0.0, ""}}, 0.2), PerceptionError);
}

TEST(Calibration, YamlRoundTripsWithRosparamReadableFloats) {
  const DetectionNoiseModel model{1.25e-5, 3.5};
  const std::string text = detectionNoiseYaml(model, 0.2, {"fitted by a test"});
  // YAML 1.1 reads 1e-05 as a string: every number has a dot and a signed exponent.
  EXPECT_NE(text.find("detection_coefficient: 1.250000e-05"), std::string::npos) << text;
  EXPECT_NE(text.find("detection_exponent: 3.500000e+00"), std::string::npos) << text;
  const std::string path = ::testing::TempDir() + "/unik_noise.yaml";
  std::ofstream(path) << text;
  const SensorModel back = readDetectionNoiseYaml(path);
  EXPECT_DOUBLE_EQ(back.target_detection.coefficient, model.coefficient);
  EXPECT_DOUBLE_EQ(back.target_detection.exponent, model.exponent);
  // Without empty_detection_* the same model holds for empty cells.
  EXPECT_DOUBLE_EQ(back.empty_detection.coefficient, model.coefficient);
  EXPECT_DOUBLE_EQ(back.empty_detection.exponent, model.exponent);
  EXPECT_DOUBLE_EQ(back.report_threshold, 0.2);
  const DetectionNoiseModel empty{2.5e-4, 0.5};
  std::ofstream(path) << detectionNoiseYaml(model, 0.25, {"fitted by a test"}, empty);
  const SensorModel both = readDetectionNoiseYaml(path);
  EXPECT_DOUBLE_EQ(both.target_detection.coefficient, model.coefficient);
  EXPECT_DOUBLE_EQ(both.empty_detection.coefficient, empty.coefficient);
  EXPECT_DOUBLE_EQ(both.empty_detection.exponent, empty.exponent);
  EXPECT_DOUBLE_EQ(both.report_threshold, 0.25);
  std::ofstream(path) << "sensor:\n  detection_exponent: 2.0\n";
  try {
    readDetectionNoiseYaml(path);
    ADD_FAILURE() << "no error";
  } catch (const PerceptionError& e) {
    EXPECT_NE(std::string(e.what()).find("detection_coefficient"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace unik::perception

namespace unik::perception {
namespace {

// Every shipped calibration (config/perception/detection_noise_*.yaml) loads.
class ShippedCalibration : public ::testing::TestWithParam<const char*> {};

TEST_P(ShippedCalibration, Loads) {
  const DetectionNoiseModel model =
      readDetectionNoiseYaml(std::string(UNIK_SOURCE_DIR) + "/config/perception/" + GetParam()).target_detection;
  EXPECT_TRUE(model.validate().empty());
  EXPECT_GT(model.variance(3.0), model.variance(1.0) * 0.99) << "sigma^2 does not fall with distance";
}

INSTANTIATE_TEST_SUITE_P(Config, ShippedCalibration,
                         ::testing::Values("detection_noise_camera_1280x736.yaml", "detection_noise_camera_960x544.yaml",
                                           "detection_noise_camera_1280x736_44deg.yaml",
                                           "detection_noise_camera_960x544_44deg.yaml",
                                           "detection_noise_ue4_960x544.yaml"));

}  // namespace
}  // namespace unik::perception

namespace unik::perception {
namespace {

// Empty cells that never read above the threshold: the likelihood has no
// maximum (it grows as sigma -> 0), so the fit is the largest constant sigma
// with erf(t / (sigma sqrt 2))^N = 0.05.
TEST(Calibration, SilentEmptyCellsGiveTheNoFalseAlarmBound) {
  const double t = 0.2;
  std::vector<CalibrationSample> silent;
  for (int i = 0; i < 1000; ++i) silent.push_back({1.0 + (i % 5), false, 0.0, "rendered"});
  const NoiseFit fit = fitDetectionNoise(silent, t);
  ASSERT_TRUE(fit.upper_bound);
  EXPECT_EQ(fit.model.exponent, 0.0);
  const double sigma = std::sqrt(fit.model.coefficient);
  EXPECT_NEAR(std::pow(std::erf(t / (sigma * std::sqrt(2.0))), 1000), 1.0 - kNoFalseAlarmConfidence, 1e-9);
  EXPECT_NEAR(sigma, 0.0674, 0.0005);  // P(|n| > t) = 2.99e-3 per cell: t / sigma = z(0.9985) = 2.968
  // One false alarm: a maximum-likelihood fit again.
  silent.push_back({3.0, false, 0.4, "rendered"});
  EXPECT_FALSE(fitDetectionNoise(silent, t).upper_bound);
}

}  // namespace
}  // namespace unik::perception
