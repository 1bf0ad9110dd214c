#include "unik_search/perception/calibration.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

#include "unik_search/core/sensor_file.hpp"
#include "unik_search/perception/error.hpp"

namespace unik::perception {
namespace {

double logNormalCdf(double x) { return std::log(std::max(0.5 * std::erfc(-x / std::sqrt(2.0)), 1e-300)); }

double totalLogLikelihood(const std::vector<CalibrationSample>& samples, double log_coefficient, double exponent,
                          double threshold) {
  double total = 0.0;
  for (const CalibrationSample& s : samples) {
    const double variance = std::exp(log_coefficient) * std::pow(s.range_cells, exponent);
    total += sampleLogLikelihood(s, std::sqrt(variance), threshold);
  }
  return total;
}

// Maximises a unimodal-enough function of one variable on [lo, hi].
template <typename F>
double goldenSection(F&& f, double lo, double hi, int iterations) {
  const double ratio = (std::sqrt(5.0) - 1.0) / 2.0;
  double a = lo, b = hi;
  double c = b - ratio * (b - a), d = a + ratio * (b - a);
  double fc = f(c), fd = f(d);
  for (int i = 0; i < iterations; ++i) {
    if (fc > fd) {
      b = d;
      d = c;
      fd = fc;
      c = b - ratio * (b - a);
      fc = f(c);
    } else {
      a = c;
      c = d;
      fc = fd;
      d = a + ratio * (b - a);
      fd = f(d);
    }
  }
  return 0.5 * (a + b);
}

std::string yamlFloat(double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.6e", v);
  return buffer;
}

}  // namespace

double sampleLogLikelihood(const CalibrationSample& s, double sigma, double t) {
  const double deviation = s.target ? 1.0 - s.y : s.y;
  if (!s.target && s.y >= 1.0) {
    // Clipped at 1 (eq. 1 keeps y in [0, 1]): deviation at least 1.
    return std::log(std::max(std::erfc(1.0 / (sigma * std::sqrt(2.0))), 1e-300));
  }
  if (s.y > 0.0) {
    // Half-normal density of the deviation.
    const double z = deviation / sigma;
    return std::log(2.0) - std::log(sigma) - 0.5 * std::log(2.0 * M_PI) - 0.5 * z * z;
  }
  if (s.target) {
    // Missed target: deviation above 1 - t, P = 2 (1 - Phi((1 - t) / sigma)).
    return std::log(2.0) + logNormalCdf(-(1.0 - t) / sigma);
  }
  // Empty cell read as 0: deviation below t, P = 2 Phi(t / sigma) - 1.
  return std::log(std::max(std::erf(t / (sigma * std::sqrt(2.0))), 1e-300));
}

NoiseFit fitDetectionNoise(const std::vector<CalibrationSample>& samples, double confidence_threshold) {
  std::set<double> ranges;
  for (const CalibrationSample& s : samples) {
    if (!(s.range_cells > 0.0) || !std::isfinite(s.range_cells) || !(s.y >= 0.0 && s.y <= 1.0)) {
      throw PerceptionError("calibration sample with range " + std::to_string(s.range_cells) + " cells and y " +
                            std::to_string(s.y) + " is invalid (range > 0, y in [0, 1])");
    }
    ranges.insert(s.range_cells);
  }
  if (ranges.size() < 2) throw PerceptionError("calibration needs samples at two or more distinct ranges");
  if (!(confidence_threshold > 0.0 && confidence_threshold < 1.0)) {
    throw PerceptionError("confidence threshold must be in (0, 1)");
  }
  const bool only_silent_empty_cells =
      std::all_of(samples.begin(), samples.end(), [](const CalibrationSample& s) { return !s.target && s.y == 0.0; });
  if (only_silent_empty_cells) {
    // erf(t / (sigma sqrt 2))^N = 1 - confidence, solved for sigma by bisection (erf falls as sigma grows).
    const double per_cell = std::pow(1.0 - kNoFalseAlarmConfidence, 1.0 / static_cast<double>(samples.size()));
    double lo = 1e-6, hi = 1e3;
    for (int i = 0; i < 200; ++i) {
      const double mid = std::sqrt(lo * hi);
      (std::erf(confidence_threshold / (mid * std::sqrt(2.0))) > per_cell ? lo : hi) = mid;
    }
    NoiseFit bound;
    bound.model = {lo * lo, 0.0};
    bound.samples = static_cast<int>(samples.size());
    bound.log_likelihood = totalLogLikelihood(samples, std::log(bound.model.coefficient), 0.0, confidence_threshold);
    bound.upper_bound = true;
    return bound;
  }
  const double log_lo = std::log(1e-8), log_hi = std::log(1e3);
  auto best_for_exponent = [&](double exponent, double* log_coefficient) {
    *log_coefficient = goldenSection(
        [&](double lc) { return totalLogLikelihood(samples, lc, exponent, confidence_threshold); }, log_lo, log_hi, 40);
    return totalLogLikelihood(samples, *log_coefficient, exponent, confidence_threshold);
  };
  // A coarse scan of the exponent, then golden section around the best.
  double best_exponent = 0.0, best_ll = -INFINITY, lc = 0.0;
  for (double p = 0.0; p <= 8.0 + 1e-9; p += 0.25) {
    const double ll = best_for_exponent(p, &lc);
    if (ll > best_ll) {
      best_ll = ll;
      best_exponent = p;
    }
  }
  const double exponent = goldenSection([&](double p) { return best_for_exponent(p, &lc); },
                                        std::max(0.0, best_exponent - 0.25), std::min(8.0, best_exponent + 0.25), 25);
  NoiseFit fit;
  fit.log_likelihood = best_for_exponent(exponent, &lc);
  fit.model.coefficient = std::exp(lc);
  fit.model.exponent = exponent;
  fit.samples = static_cast<int>(samples.size());
  fit.targets = static_cast<int>(std::count_if(samples.begin(), samples.end(), [](const auto& s) { return s.target; }));
  return fit;
}

std::string detectionNoiseYaml(const DetectionNoiseModel& target, double report_threshold,
                               const std::vector<std::string>& comment,
                               const std::optional<DetectionNoiseModel>& empty) {
  std::ostringstream out;
  for (const std::string& line : comment) out << "# " << line << "\n";
  out << "sensor:\n"
      << "  detection_coefficient: " << yamlFloat(target.coefficient)
      << "  # sigma^2(l) = coefficient * l^exponent, l in cells, of targets" << (empty ? "" : " and empty cells")
      << " (DetectionNoiseModel::coefficient)\n"
      << "  detection_exponent: " << yamlFloat(target.exponent) << "  # DetectionNoiseModel::exponent\n";
  if (empty) {
    out << "  empty_detection_coefficient: " << yamlFloat(empty->coefficient) << "  # sigma^2(l) of empty cells\n"
        << "  empty_detection_exponent: " << yamlFloat(empty->exponent) << "\n";
  }
  out << "  report_threshold: " << yamlFloat(report_threshold)
      << "  # the detector's confidence threshold: readings below it are censored (reported as 0)\n";
  return out.str();
}

SensorModel readDetectionNoiseYaml(const std::string& path) {
  SensorModel model;
  std::vector<std::string> keys;
  if (const std::string e = applySensorFile(path, &model, &keys); !e.empty()) throw PerceptionError(e);
  for (const char* required : {"detection_coefficient", "detection_exponent"}) {
    if (std::find(keys.begin(), keys.end(), required) == keys.end()) {
      throw PerceptionError("'" + path + "' lacks sensor/" + required);
    }
  }
  return model;
}

}  // namespace unik::perception
