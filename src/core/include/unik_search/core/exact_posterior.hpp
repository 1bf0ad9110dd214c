#pragma once
// The exact Bayes posterior over target configurations (sets of occupied
// cells) under the simulator's generating model, for small problems: a
// yardstick for the other methods (docs/exact_posterior.md). It does not
// know k: every configuration of at most max_targets cells, with the
// occupancy filter's per-cell prior (independent Bernoulli cells) truncated
// there. The likelihood is written apart from the filter's: the landing of
// a perceived target is found by bisecting the simulator's own landing rule
// along the perceived range, and the detection probabilities come from
// numerical integration of the sensor's density (one-sided Gaussian,
// clipped or truncated to [0, 1], readings below the report threshold
// reported as 0).
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "unik_search/core/estimator.hpp"
#include "unik_search/core/occupancy.hpp"
#include "unik_search/core/sensor.hpp"

namespace unik {

struct ExactPosteriorParams {
  // K_max: the largest number of targets a hypothesis holds. Hypotheses with
  // more targets have prior 0 (the truncation of the per-cell prior).
  int max_targets = 2;
  // The agents' sensor's noise shape (methodParamsForSensor sets it).
  DetectionNoiseShape noise_shape = DetectionNoiseShape::kClipped;
  // Refuse grids whose hypotheses are more than this (each costs 8 bytes of
  // log-weight and 4 bytes per target: 4e6 hypotheses of 2 targets ~ 64 MB).
  int64_t max_hypotheses = 4'000'000;
  std::string validate() const;
};

// sum_{k=0}^{max_targets} C(cells, k), or -1 when it exceeds `limit`.
int64_t exactHypothesisCount(int cells, int max_targets, int64_t limit);
// Empty when the exact posterior fits; else why not (grid, K_max, count, limit).
std::string exactPosteriorFits(const GridGeometry& grid, const ExactPosteriorParams& params);

// Where a target at cell offset (dx, dy) from the robot's cell is perceived:
// the simulator's rule (perceivedLabels: perceived range r + N(0, r_u^2),
// r = hypot(dx, dy), the cell of robot centre + (perceived / r) (dx, dy))
// integrated over the perceived range. Each entry: the landed cell's offset
// and its probability; `missed` is the probability of a perceived range <= 0.
// Found by bisection on the landing rule (a straight ray meets each cell in
// one interval), masses from the normal distribution function.
struct ExactLanding {
  struct Entry {
    int dx = 0;
    int dy = 0;
    double probability = 0.0;
  };
  std::vector<Entry> entries;
  double behind = 0.0;  // P(perceived range <= 0)
};
ExactLanding exactLanding(int dx, int dy, double radial_sigma_cells);

// One row's reading y at `range_cells` under the sensor: log p(y | label) for
// label 0 (empty) and 1 (a target perceived there), each a density where the
// reading has one and the log of a probability where it is a point mass (a
// clipped reading at 0 or 1, a reading reported as 0 below the report
// threshold). Where one label has a point mass at y and the other a density,
// the density's label reads -inf (probability 0 against the mass).
struct RowLogLikelihood {
  double empty = 0.0;
  double target = 0.0;
};
RowLogLikelihood exactRowLogLikelihood(double y, double range_cells, const OccupancyParams& model,
                                       DetectionNoiseShape shape);
// The integral of the half-normal density of variance `variance` over [a, b]
// (0 <= a <= b, b may be +inf), by composite Gauss-Legendre quadrature on
// panels of at most sigma / 8, and its log (computed relative to the density
// at a, so a far tail such as P(|n| > 0.8) at sigma 0.01 keeps its log).
double halfNormalMassByQuadrature(double a, double b, double variance);
double logHalfNormalMassByQuadrature(double a, double b, double variance);

struct ExactRowModel;  // the quadratures of one range (exact_posterior.cpp)

class ExactPosterior : public Estimator {
 public:
  // `model`: the prior, sigma^2(l) of both labels, r_u, the report threshold
  // and the support rule (the same parameters the occupancy filter takes).
  // Throws std::invalid_argument when the hypotheses do not fit.
  ExactPosterior(const GridGeometry& grid, const OccupancyParams& model, const ExactPosteriorParams& params);

  // Bayes' rule over every hypothesis: log-weight += log p(y | S), summed
  // over the targets' landing outcomes term by term in log space. A target
  // in a row of visibility v is seen with probability v; unseen, it lights
  // no row (Measurement::visibility; docs/exact_posterior.md).
  void integrate(const Measurement& measurement) override;
  // P(cell occupied | measurements): the sum of the weights of the
  // hypotheses holding it.
  Eigen::VectorXd mean() const override;
  Eigen::VectorXd varianceDiagonal() const override;
  // As the occupancy filter's rule: P >= 0.5 (probability) or > max / 2.
  std::vector<int> support() const override;
  // The posterior mass of the one hypothesis equal to support() (0 when no
  // hypothesis is: more than max_targets cells reported).
  double probabilityDone() const override;
  std::string name() const override { return "exact"; }
  std::unique_ptr<Estimator> clone() const override;

  int64_t hypothesisCount() const { return static_cast<int64_t>(log_weight_.size()); }
  // Cells of hypothesis h (sorted), and its posterior probability.
  std::vector<int> hypothesisCells(int64_t h) const;
  double hypothesisProbability(int64_t h) const;
  // log p(y | S) - log p(y | no target in view), for the configuration `cells`
  // (what integrate() adds to that hypothesis's log-weight, up to a constant).
  double logLikelihood(const Measurement& measurement, const std::vector<int>& cells) const;
  // Measurements that no hypothesis could explain (more than max_targets
  // targets in view under a point-mass reading); left out of the posterior.
  int measurementsInconsistent() const { return inconsistent_; }

 private:
  const ExactLanding& landing(int dx, int dy) const;
  // Per-measurement row data: the rows' log-likelihood gains and the lit
  // rows each in-view cell's target may produce.
  struct RowData;
  void prepare(const Measurement& m, RowData* rows) const;
  double inViewScore(const RowData& rows, const int* view_rows, int count) const;

  GridGeometry grid_;
  OccupancyParams model_;
  ExactPosteriorParams params_;
  // Hypothesis h holds cells_[h * K_max ...], -1 padded; shared by clones.
  std::shared_ptr<const std::vector<int>> cells_;
  std::vector<double> log_weight_;  // unnormalized, max 0 after each update
  int inconsistent_ = 0;
  mutable std::vector<std::shared_ptr<const ExactLanding>> landing_cache_;  // by offset, filled on first use
  mutable std::map<double, std::shared_ptr<const ExactRowModel>> row_models_;  // by range [cells]
};

}  // namespace unik
