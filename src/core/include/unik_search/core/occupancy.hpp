#pragma once
// Occupancy filter: per-cell posterior probability that a cell holds a target,
// updated with the sensor's generative likelihood (eq. 1's one-sided Gaussian
// detection noise, eq. 2's radial location noise as a mixture over the cells a
// target may be perceived in). docs/occupancy.md derives it and reports its
// measured distance from exact Bayes.
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "unik_search/core/action.hpp"
#include "unik_search/core/estimator.hpp"
#include "unik_search/core/noise.hpp"

namespace unik {

// Which cells the filter reports as holding a target.
enum class SupportRule {
  kProbability,  // posterior probability >= 0.5 (the Bayes decision for 0-1 loss)
  kMaxHalf,      // estimatedSupport(): > max / 2, the rule of UnIK, LU and NATS
};
const char* toString(SupportRule rule);
bool parseSupportRule(const std::string& text, SupportRule* out);

// What the `robust` method adds to the row likelihood (docs/occupancy.md,
// "The robust filter"): a reading can always be an outlier. Both 0: the
// calibrated likelihood alone, the `occupancy` method's, bit for bit.
struct RowRobustness {
  // Probability that an empty row's reading is clutter: drawn from the
  // uniform density on [c, 1] (c = report_threshold: a detector reports
  // nothing below it) instead of the empty cells' half-normal. Bounds one
  // reading's evidence for a target by log((1 - miss) f_1max / (false_alarm /
  // (1 - c))), f_1max = 2 / sqrt(2 pi sigma_1^2(l)) (the density at y = 1).
  double false_alarm = 0.0;
  // Probability that a target's row reads as an empty row would (clutter
  // included): bounds one reading's evidence against a target by log(miss).
  double miss = 0.0;
  bool enabled() const { return false_alarm > 0.0 || miss > 0.0; }
  std::string validate() const;  // each in [0, 0.5]
};

struct OccupancyParams {
  // Prior probability that a cell holds a target. 0.02 is k / M of the
  // paper's 16x16, k = 5 setting (5 / 256 = 0.0195); the filter is calibrated
  // when worlds are drawn with this density and the support rule needs about
  // log(0.98 / 0.02) = 3.9 nats of evidence to report a cell.
  double prior_probability = 0.02;
  // sigma^2(l) of a row whose perceived label is 1 (a target) and 0 (empty).
  DetectionNoiseModel target_detection;
  DetectionNoiseModel empty_detection;
  LocationNoiseModel location;  // r_u the filter assumes
  // Readings below this are censored (SensorModel::report_threshold): y < c
  // says only that the detector's confidence was below c, so a row reads
  // P(y < c | label) instead of a density (docs/occupancy.md). 0: no censoring.
  double report_threshold = 0.0;
  SupportRule support_rule = SupportRule::kProbability;
  RowRobustness robustness;  // off: the occupancy method
  std::string validate() const;
};

// log p(y | xi = 1) and log p(y | xi = 0) of the calibrated (not robust)
// sensor model at variances sigma_1^2, sigma_0^2: half-normal densities, or
// below the report threshold c the censored probabilities P(y < c | label).
struct CalibratedRow {
  double log_target = 0.0;
  double log_empty = 0.0;
  bool censored = false;
};
CalibratedRow calibratedRow(double y, double target_variance, double empty_variance, double c);

// log(exp(a) + exp(b)) without overflow; -inf when both are.
double logAddExp(double a, double b);

// log of the half-normal density of `distance` >= 0 with variance `variance`:
// log(2 / sqrt(2 pi variance)) - distance^2 / (2 variance).
double halfNormalLogDensity(double distance, double variance);

// log p(y | xi = 1) - log p(y | xi = 0) for one row at `range_cells`: xi = 1
// reads y = 1 - |n|, xi = 0 reads y = |n|. y at 0 or 1 is a density value
// like any other (no point mass). y below params.report_threshold c is
// censored: log P(|n_1| > 1 - c) - log P(|n_0| < c), i.e.
// log erfc((1 - c) / (sigma_1 sqrt 2)) - log erf(c / (sigma_0 sqrt 2)).
//
// With params.robustness enabled: log p~(y | 1) - log p~(y | 0) of the
// robust model, p~(y | 0) = (1 - e_fa) p(y | 0) + e_fa u(y), u uniform on
// [c, 1] (mass 0 below c), and p~(y | 1) = (1 - e_miss) p(y | 1) + e_miss
// p~(y | 0); it lies in [log e_miss, log(e_miss + (1 - e_miss) (1 - c)
// f_1max / e_fa)] (RowRobustness), and tends to the calibrated ratio as both
// tend to 0.
double rowLogLikelihoodRatio(double y, double range_cells, const OccupancyParams& params);

// Where a target at cell offset (dx, dy) from the robot's cell is perceived:
// at range r + N(0, r_u^2) along its line of sight, in the cell containing
// that point (the ground truth of perceivedLabels). Each entry is a cell
// offset and the Gaussian mass of the range interval the ray spends in it.
// Mass at perceived range <= 0, beyond r + 6 r_u, and cells reached with
// less than 1e-9 are left out (missed).
struct Landing {
  int dx = 0;
  int dy = 0;
  double probability = 0.0;
};
std::vector<Landing> radialLanding(int dx, int dy, double radial_sigma_cells);

class OccupancyFilter : public Estimator {
 public:
  // `name`: what name() reports ("occupancy", or "robust" for the robust
  // method: the same filter with params.robustness on).
  OccupancyFilter(const GridGeometry& grid, const OccupancyParams& params, std::string name = "occupancy");

  // Assumed-density filtering: for each row's cell c, the exact posterior
  // odds ratio p(y | beta_c = 1) / p(y | beta_c = 0) with the other cells at
  // their current marginals and the rows' occupancies from them treated as
  // independent (noisy-OR); then the posterior is projected back onto
  // independent cells. O(Q * landing rows) per measurement. A target in a
  // row of visibility v (Measurement::visibility) is seen with probability
  // v: its landings are scaled by v and the rest is missed, so a hidden
  // row's cell (v = 0) keeps its log-odds exactly and the other rows read
  // as if it were empty (docs/occupancy.md, "Visibility").
  //
  // The projection makes the result depend on the order, so measurements are
  // integrated in canonical order (canonicallyBefore): one that sorts before
  // measurements already integrated rolls them back (exactly: each keeps the
  // log-odds it overwrote) and integrates them again after it. Any arrival
  // order of the same measurements then gives the same log-odds, bit for bit.
  // Holds every measurement integrated (its rows and Q log-odds).
  //
  // With params.robustness enabled the filter guards itself: a measurement
  // that validateMeasurement() refuses (a NaN reading or range, y outside
  // [0, 1], a cell off the grid, ...) is counted by reason and not
  // integrated. Without it (the occupancy method) callers validate, as before.
  void integrate(const Measurement& measurement) override;
  // Measurements refused by the guard above, in total and per reason.
  long long measurementsRefused() const { return refused_; }
  long long measurementsRefused(MeasurementError reason) const { return refused_by_reason_[static_cast<int>(reason)]; }
  long long measurementsReintegrated() const override { return reintegrated_; }
  // p = logistic(log-odds), computed on demand: only log-odds are stored.
  Eigen::VectorXd mean() const override;
  Eigen::VectorXd varianceDiagonal() const override;
  std::vector<int> support() const override;
  // prod over reported cells of p_c times prod over the others of 1 - p_c
  // (the filter's cells are independent), from the log-odds in log space.
  double probabilityDone() const override;
  std::string name() const override { return name_; }
  std::unique_ptr<Estimator> clone() const override;

  // log p(y | beta_c = 1, others) - log p(y | beta_c = 0, others) per row of
  // `measurement` (what integrate() adds to each row cell's log-odds).
  std::vector<double> logOddsIncrements(const Measurement& measurement) const;
  const Eigen::VectorXd& logOdds() const { return log_odds_; }
  const OccupancyParams& params() const { return params_; }
  const GridGeometry& grid() const { return grid_; }

  // How the update couples a measurement's rows: each row cell c's current
  // marginal p_c and where a target in it would be perceived, the rows j
  // with v_c L(c -> j) (radialLanding times row c's visibility, FOV rows
  // only; the rest is missed).
  struct RowCoupling {
    std::vector<double> cell_probability;  // p_c per row
    std::vector<int> entry_start;          // row c's landings: entries[entry_start[c] .. entry_start[c + 1])
    std::vector<std::pair<int, double>> entries;  // (row j, v_c L(c -> j))
  };
  RowCoupling rowCoupling(const Measurement& measurement) const;
  // The measurements integrated, in canonical order (operator observations included).
  size_t heldCount() const { return held_.size(); }
  const CanonicalKey& heldKey(size_t index) const { return held_[index].key; }
  Measurement heldMeasurementAt(size_t index) const;
  // The row likelihood the filter applies to `agent_id`'s measurements:
  // params() unless setAgentRowModel gave that agent its own.
  const OccupancyParams& rowModel(int agent_id) const;
  // Gives `agent_id`'s rows their own sensor model (target_detection,
  // empty_detection, report_threshold, robustness of `model`; its prior,
  // location noise and support rule are ignored) and re-integrates every
  // held measurement from the prior in canonical order: the log-odds are
  // then bit for bit those of a fresh filter with these models fed the same
  // measurements. Throws std::invalid_argument when `model` is invalid.
  void setAgentRowModels(const std::vector<std::pair<int, OccupancyParams>>& models);

  // |log-odds| is kept below this so that no cell becomes certain: a wrong
  // detection can still be undone by later measurements (p in [1e-15, 1 - 1e-15]).
  static constexpr double kMaxLogOdds = 34.5;

 private:
  // Landing lists for offsets within +-kCacheReach cells, filled on first use.
  static constexpr int kCacheReach = 32;
  const std::vector<Landing>& landing(int dx, int dy) const;
  void computeIncrements(const Measurement& measurement, std::vector<double>* increments) const;
  // Fills local_rows_, entries_, entry_start_, empty_product_ and
  // row_probability_ for `measurement` (what both the update and
  // rowTargetProbabilities read).
  void prepareRows(const Measurement& measurement) const;
  // A measurement integrated: its key, action and rows (in held_rows_).
  struct Held {
    CanonicalKey key;
    SensingAction action;
    size_t first_row = 0;
    int rows = 0;
  };
  // One row of a held measurement and the log-odds of its cell before the
  // measurement was integrated (what a roll-back restores).
  struct HeldRow {
    int cell = 0;
    double y = 0.0;
    double range = 0.0;
    double visibility = 1.0;  // Measurement::visibility of the row (1: fully seen)
    double overwritten = 0.0;
  };
  // Adds one measurement's evidence; stores the log-odds it overwrote in rows[r].overwritten.
  void apply(const Measurement& measurement, HeldRow* rows);
  Measurement& heldMeasurement(const Held& held);

  std::vector<Held> held_;         // in canonical order
  std::vector<HeldRow> held_rows_; // in arrival order
  Measurement replay_scratch_;
  long long reintegrated_ = 0;
  long long refused_ = 0;
  long long refused_by_reason_[kMeasurementErrorCount] = {};
  std::string name_;
  // Per-agent row models (setAgentRowModels), by agent id; absent: params_.
  std::vector<std::pair<int, OccupancyParams>> agent_row_models_;

  GridGeometry grid_;
  OccupancyParams params_;
  Eigen::VectorXd log_odds_;
  mutable std::vector<std::vector<Landing>> landing_cache_;
  mutable std::vector<unsigned char> landing_ready_;
  mutable std::vector<Landing> landing_scratch_;
  // Per-measurement scratch (no allocation in steady state).
  struct RowLanding {
    int row;
    double probability;
  };
  mutable std::vector<int> local_rows_;  // offset window -> row index, -1 outside the FOV
  mutable std::vector<RowLanding> entries_;
  mutable std::vector<int> entry_start_;
  mutable std::vector<double> empty_product_;
  mutable std::vector<double> row_log_ratio_;
  mutable std::vector<double> row_probability_;
  mutable std::vector<double> term_scratch_;
  std::vector<double> increment_scratch_;
};

}  // namespace unik
