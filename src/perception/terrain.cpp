#include "unik_search/perception/terrain.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace unik::perception {
namespace {

constexpr double kRelativeStep = 0.01;  // march step as a share of the depth
constexpr int kSegmentSamples = 32;     // samples between exact re-evaluations of the sines

}  // namespace

void intersectColumn(const TerrainHeightField& terrain, const Eigen::Vector2d& origin_m, double eye_height_m,
                     const Eigen::Vector2d& direction, const std::vector<double>& drop, std::vector<GroundHit>* hits) {
  hits->assign(drop.size(), GroundHit{std::numeric_limits<double>::infinity(), Eigen::Vector2d::Zero()});
  if (drop.empty() || !(drop[0] > 0.0)) return;
  const double a = terrain.amplitude();
  const std::vector<TerrainHeightField::Wave>& waves = terrain.waves();
  const size_t n = waves.size();
  // Along the column the height is sum_i weight_i sin(alpha_i t + beta_i):
  // the sines advance by rotation between exact evaluations.
  std::vector<double> alpha(n), beta(n), s(n), c(n), rot_s(n), rot_c(n);
  for (size_t i = 0; i < n; ++i) {
    alpha[i] = waves[i].k.dot(direction);
    beta[i] = waves[i].k.dot(origin_m) + waves[i].phase;
  }
  struct Sample {
    double t, h;
    Eigen::Vector2d g;
  };
  auto evaluate = [&](double t) {
    Sample x{t, 0.0, Eigen::Vector2d::Zero()};
    for (size_t i = 0; i < n; ++i) {
      x.h += waves[i].weight * s[i];
      x.g += waves[i].weight * c[i] * waves[i].k;
    }
    return x;
  };
  auto exactAt = [&](double t) {
    for (size_t i = 0; i < n; ++i) {
      s[i] = std::sin(alpha[i] * t + beta[i]);
      c[i] = std::cos(alpha[i] * t + beta[i]);
    }
    return evaluate(t);
  };
  double dt = 0.0;
  int in_segment = kSegmentSamples;
  auto next = [&](const Sample& from) {
    if (in_segment == kSegmentSamples) {
      // A new segment: exact sines here, the step 1 % of the depth.
      exactAt(from.t);
      dt = kRelativeStep * from.t;
      for (size_t i = 0; i < n; ++i) {
        rot_s[i] = std::sin(alpha[i] * dt);
        rot_c[i] = std::cos(alpha[i] * dt);
      }
      in_segment = 0;
    }
    ++in_segment;
    for (size_t i = 0; i < n; ++i) {
      const double s1 = s[i] * rot_c[i] + c[i] * rot_s[i];
      c[i] = c[i] * rot_c[i] - s[i] * rot_s[i];
      s[i] = s1;
    }
    return evaluate(from.t + dt);
  };
  // The steepest ray cannot meet the ground before it is down to the
  // highest crest: start just short of that.
  Sample prev = exactAt(std::max(1e-3, 0.999 * (eye_height_m - a) / drop[0]));
  Sample cur = next(prev);
  for (size_t r = 0; r < drop.size(); ++r) {
    const double b = drop[r];
    if (!(b > 0.0)) return;  // at or above the horizon: the eye is above every crest
    auto above = [&](const Sample& x) { return eye_height_m - b * x.t - x.h; };  // ray over ground [m]
    if (above(prev) <= 0.0) {  // the eye is below the ground here (not for a valid renderer)
      (*hits)[r] = GroundHit{prev.t, prev.g};
      continue;
    }
    // Beyond (eye + a) / b the ray is below the lowest trough: it meets the
    // ground before, so the march ends.
    while (above(cur) > 0.0) {
      prev = cur;
      cur = next(prev);
    }
    const double fp = above(prev), fc = above(cur);
    const double lambda = fp / (fp - fc);
    (*hits)[r] = GroundHit{prev.t + lambda * (cur.t - prev.t), prev.g + lambda * (cur.g - prev.g)};
  }
}

}  // namespace unik::perception
