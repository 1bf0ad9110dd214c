#include "unik_search/core/occupancy.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "unik_search/core/operator_observation.hpp"

namespace unik {

namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();

// Standard normal CDF.
double normalCdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

// Mass of N(mean, sigma^2) on [a, b], computed on the tail side that keeps
// precision (both bounds above the mean: upper tails).
double normalMass(double a, double b, double mean, double sigma) {
  const double za = (a - mean) / sigma;
  const double zb = (b - mean) / sigma;
  if (za > 0.0) return normalCdf(-za) - normalCdf(-zb);
  return normalCdf(zb) - normalCdf(za);
}

double logistic(double log_odds) { return 1.0 / (1.0 + std::exp(-log_odds)); }

}  // namespace

const char* toString(SupportRule rule) {
  return rule == SupportRule::kProbability ? "probability" : "max_half";
}

bool parseSupportRule(const std::string& text, SupportRule* out) {
  if (text == "probability") {
    *out = SupportRule::kProbability;
  } else if (text == "max_half") {
    *out = SupportRule::kMaxHalf;
  } else {
    return false;
  }
  return true;
}

std::string OccupancyParams::validate() const {
  if (!(prior_probability > 0.0 && prior_probability < 1.0)) {
    return "occupancy prior probability must be in (0, 1), got " + std::to_string(prior_probability);
  }
  for (const std::string& e : {target_detection.validate(), empty_detection.validate(), location.validate()}) {
    if (!e.empty()) return "occupancy: " + e;
  }
  if (!(report_threshold >= 0.0 && report_threshold < 1.0)) {
    return "occupancy report threshold must be in [0, 1), got " + std::to_string(report_threshold);
  }
  return robustness.validate();
}

std::string RowRobustness::validate() const {
  if (!(false_alarm >= 0.0 && false_alarm <= 0.5)) {
    return "robust false-alarm probability must be in [0, 0.5], got " + std::to_string(false_alarm);
  }
  if (!(miss >= 0.0 && miss <= 0.5)) return "robust miss probability must be in [0, 0.5], got " + std::to_string(miss);
  return {};
}

double logAddExp(double a, double b) {
  const double hi = std::max(a, b);
  if (hi == kNegInf) return hi;
  return hi + std::log1p(std::exp(std::min(a, b) - hi));
}

double halfNormalLogDensity(double distance, double variance) {
  return std::log(2.0 / std::sqrt(2.0 * M_PI * variance)) - distance * distance / (2.0 * variance);
}

CalibratedRow calibratedRow(double y, double target_variance, double empty_variance, double c) {
  if (y < c) {
    // Censored: both labels' probability of reading below c. erfc keeps
    // precision in the far tail where a near target almost never misses.
    const double below_if_target = std::erfc((1.0 - c) / std::sqrt(2.0 * target_variance));
    const double below_if_empty = std::erf(c / std::sqrt(2.0 * empty_variance));
    return {std::log(below_if_target), std::log(below_if_empty), true};
  }
  return {halfNormalLogDensity(1.0 - y, target_variance), halfNormalLogDensity(y, empty_variance), false};
}

namespace {

// The robust mixture of rowLogLikelihoodRatio (see there). Both components
// in log space: a close reading's calibrated log p(y | 0) can be -100 nats.
double robustRowLogLikelihoodRatio(const CalibratedRow& row, const RowRobustness& robustness, double c) {
  // Clutter is uniform on [c, 1]: density 1 / (1 - c) above c, none below.
  const double log_clutter = row.censored ? kNegInf : -std::log1p(-c);
  const double log_empty = logAddExp(std::log1p(-robustness.false_alarm) + row.log_empty,
                                     std::log(robustness.false_alarm) + log_clutter);
  return logAddExp(std::log(robustness.miss), std::log1p(-robustness.miss) + row.log_target - log_empty);
}

}  // namespace

double rowLogLikelihoodRatio(double y, double range_cells, const OccupancyParams& params) {
  const double target_variance = params.target_detection.variance(range_cells);
  const double empty_variance = params.empty_detection.variance(range_cells);
  const double c = params.report_threshold;
  if (params.robustness.enabled()) {
    return robustRowLogLikelihoodRatio(calibratedRow(y, target_variance, empty_variance, c), params.robustness, c);
  }
  if (y >= c && target_variance == empty_variance) {
    // Same sigma^2: the normalizers cancel, ((2y - 1) / (2 sigma^2)) exactly.
    return (2.0 * y - 1.0) / (2.0 * target_variance);
  }
  const CalibratedRow row = calibratedRow(y, target_variance, empty_variance, c);
  return row.log_target - row.log_empty;
}

std::vector<Landing> radialLanding(int dx, int dy, double radial_sigma_cells) {
  std::vector<Landing> out;
  const double range = std::hypot(static_cast<double>(dx), static_cast<double>(dy));
  if (range <= 0.0) return out;
  if (radial_sigma_cells <= 0.0) {
    out.push_back({dx, dy, 1.0});
    return out;
  }
  const double ux = dx / range;
  const double uy = dy / range;
  constexpr double kSigmas = 6.0;  // mass beyond: 1e-9
  const double lo = std::max(0.0, range - kSigmas * radial_sigma_cells);
  const double hi = range + kSigmas * radial_sigma_cells;
  // The ray p(s) = s u (robot's cell centre at 0) crosses cell borders at
  // coordinates k + 1/2; between consecutive crossings it is in one cell.
  std::vector<double> breaks{lo, hi};
  for (double u : {ux, uy}) {
    if (u == 0.0) continue;
    const double a = std::min(lo * u, hi * u);
    const double b = std::max(lo * u, hi * u);
    for (double k = std::floor(a - 0.5); k <= std::ceil(b - 0.5); k += 1.0) {
      const double s = (k + 0.5) / u;
      if (s > lo && s < hi) breaks.push_back(s);
    }
  }
  std::sort(breaks.begin(), breaks.end());
  for (size_t i = 0; i + 1 < breaks.size(); ++i) {
    const double a = breaks[i];
    const double b = breaks[i + 1];
    if (!(b > a)) continue;
    const double mid = 0.5 * (a + b);
    const int cx = static_cast<int>(std::floor(mid * ux + 0.5));
    const int cy = static_cast<int>(std::floor(mid * uy + 0.5));
    const double mass = normalMass(a, b, range, radial_sigma_cells);
    if (!out.empty() && out.back().dx == cx && out.back().dy == cy) {
      out.back().probability += mass;
    } else {
      out.push_back({cx, cy, mass});
    }
  }
  // Cells reached with less than 1e-9 are left out (missed): they cannot move
  // a posterior and would cost a log-sum-exp term each.
  out.erase(std::remove_if(out.begin(), out.end(), [](const Landing& l) { return l.probability < 1e-9; }), out.end());
  return out;
}

OccupancyFilter::OccupancyFilter(const GridGeometry& grid, const OccupancyParams& params, std::string name)
    : name_(std::move(name)), grid_(grid), params_(params) {
  const std::string error = params.validate();
  if (!error.empty()) throw std::invalid_argument(error);
  const double prior_log_odds = std::log(params.prior_probability / (1.0 - params.prior_probability));
  log_odds_ = Eigen::VectorXd::Constant(grid.cellCount(), prior_log_odds);
  const int side = 2 * kCacheReach + 1;
  landing_cache_.resize(static_cast<size_t>(side) * side);
  landing_ready_.assign(landing_cache_.size(), 0);
}

Eigen::VectorXd OccupancyFilter::mean() const {
  return log_odds_.unaryExpr([](double l) { return logistic(l); });
}

std::unique_ptr<Estimator> OccupancyFilter::clone() const { return std::make_unique<OccupancyFilter>(*this); }

Eigen::VectorXd OccupancyFilter::varianceDiagonal() const {
  const Eigen::ArrayXd p = mean().array();
  return p * (1.0 - p);
}

std::vector<int> OccupancyFilter::support() const {
  if (params_.support_rule == SupportRule::kMaxHalf) return estimatedSupport(mean());
  std::vector<int> cells;
  for (int i = 0; i < log_odds_.size(); ++i) {
    if (log_odds_[i] >= 0.0) cells.push_back(i);
  }
  return cells;
}

double OccupancyFilter::probabilityDone() const {
  const std::vector<int> reported = support();
  std::vector<unsigned char> is_reported(static_cast<size_t>(log_odds_.size()), 0);
  for (int cell : reported) is_reported[static_cast<size_t>(cell)] = 1;
  // log p = -log(1 + e^-l), log(1 - p) = -log(1 + e^l): no 1 - p rounding.
  double log_done = 0.0;
  for (Eigen::Index i = 0; i < log_odds_.size(); ++i) {
    const double l = is_reported[static_cast<size_t>(i)] ? log_odds_[i] : -log_odds_[i];
    log_done -= l > 0.0 ? std::log1p(std::exp(-l)) : -l + std::log1p(std::exp(l));
  }
  return std::exp(log_done);
}

const std::vector<Landing>& OccupancyFilter::landing(int dx, int dy) const {
  if (std::abs(dx) > kCacheReach || std::abs(dy) > kCacheReach) {
    landing_scratch_ = radialLanding(dx, dy, params_.location.radial_sigma_cells);
    return landing_scratch_;
  }
  const size_t slot = static_cast<size_t>(dx + kCacheReach) * (2 * kCacheReach + 1) + (dy + kCacheReach);
  if (!landing_ready_[slot]) {
    landing_cache_[slot] = radialLanding(dx, dy, params_.location.radial_sigma_cells);
    landing_ready_[slot] = 1;
  }
  return landing_cache_[slot];
}

std::vector<double> OccupancyFilter::logOddsIncrements(const Measurement& m) const {
  std::vector<double> increments;
  computeIncrements(m, &increments);
  return increments;
}

void OccupancyFilter::prepareRows(const Measurement& m) const {
  const int q = static_cast<int>(m.cells.size());
  const CellCoord origin = grid_.coord(m.action.cell);
  int reach = 0;
  for (int cell : m.cells) {
    const CellCoord c = grid_.coord(cell);
    reach = std::max({reach, std::abs(c.x - origin.x), std::abs(c.y - origin.y)});
  }
  const int side = 2 * reach + 1;
  local_rows_.assign(static_cast<size_t>(side) * side, -1);
  auto slot = [&](int dx, int dy) { return static_cast<size_t>(dx + reach) * side + (dy + reach); };
  for (int r = 0; r < q; ++r) {
    const CellCoord c = grid_.coord(m.cells[r]);
    local_rows_[slot(c.x - origin.x, c.y - origin.y)] = r;
  }

  // Landing rows of every row's cell (FOV rows only: elsewhere it is missed).
  entries_.clear();
  entry_start_.assign(q + 1, 0);
  empty_product_.assign(q, 1.0);
  row_log_ratio_.resize(q);
  row_probability_.resize(q);
  for (int r = 0; r < q; ++r) row_probability_[r] = logistic(log_odds_[m.cells[r]]);
  for (int r = 0; r < q; ++r) {
    entry_start_[r] = static_cast<int>(entries_.size());
    const CellCoord c = grid_.coord(m.cells[r]);
    const double p = row_probability_[r];
    // A target in row r's cell is seen with probability v_r; unseen it lands
    // nowhere, as a target perceived outside the field of view (missed).
    // v_r = 1 leaves every landing as it was, bit for bit.
    const double visibility = rowVisibility(m, static_cast<size_t>(r));
    for (const Landing& l : landing(c.x - origin.x, c.y - origin.y)) {
      if (std::abs(l.dx) > reach || std::abs(l.dy) > reach) continue;
      const int row = local_rows_[slot(l.dx, l.dy)];
      const double seen = visibility * l.probability;
      if (row < 0 || seen <= 0.0) continue;
      entries_.push_back({row, seen});
      empty_product_[row] *= 1.0 - p * seen;
    }
  }
  entry_start_[q] = static_cast<int>(entries_.size());
}

OccupancyFilter::RowCoupling OccupancyFilter::rowCoupling(const Measurement& m) const {
  prepareRows(m);
  RowCoupling coupling;
  coupling.cell_probability = row_probability_;
  coupling.entry_start = entry_start_;
  coupling.entries.reserve(entries_.size());
  for (const RowLanding& entry : entries_) coupling.entries.emplace_back(entry.row, entry.probability);
  return coupling;
}

const OccupancyParams& OccupancyFilter::rowModel(int agent_id) const {
  for (const auto& [agent, model] : agent_row_models_) {
    if (agent == agent_id) return model;
  }
  return params_;
}

void OccupancyFilter::computeIncrements(const Measurement& m, std::vector<double>* out) const {
  const int q = static_cast<int>(m.cells.size());
  prepareRows(m);
  const OccupancyParams& row_model = rowModel(m.agent_id);
  for (int r = 0; r < q; ++r) row_log_ratio_[r] = rowLogLikelihoodRatio(m.y[r], m.ranges[r], row_model);

  std::vector<double>& increments = *out;
  increments.assign(q, 0.0);
  for (int c = 0; c < q; ++c) {
    const double p = row_probability_[c];
    double in_view = 0.0;
    // log-sum-exp over: missed, or perceived at row j.
    double terms_max = kNegInf;
    const int count = entry_start_[c + 1] - entry_start_[c];
    if (static_cast<int>(term_scratch_.size()) < count + 1) term_scratch_.resize(count + 1);
    double* const buffer = term_scratch_.data();
    int n = 0;
    for (int e = entry_start_[c]; e < entry_start_[c + 1]; ++e) {
      const RowLanding& entry = entries_[e];
      in_view += entry.probability;
      // P(no other target lands in row j) with the other cells at their marginals.
      const double keep = 1.0 - p * entry.probability;
      double empty = 1.0;
      if (keep > 1e-6) {
        empty = empty_product_[entry.row] / keep;
      } else {  // c almost surely lands there: recompute without it
        for (int other = 0; other < q; ++other) {
          if (other == c) continue;
          for (int f = entry_start_[other]; f < entry_start_[other + 1]; ++f) {
            if (entries_[f].row == entry.row) empty *= 1.0 - row_probability_[other] * entries_[f].probability;
          }
        }
      }
      empty = std::min(empty, 1.0);
      const double occupied = 1.0 - empty;
      // log of lambda_j / (empty + occupied * lambda_j): the row's evidence
      // ratio when c surely lands there vs when only the others may.
      const double a = row_log_ratio_[entry.row];
      double log_t;
      if (a >= 0.0) {
        log_t = occupied > 0.0 ? -std::log(occupied + empty * std::exp(-a)) : a;
      } else {
        log_t = a - std::log(empty + occupied * std::exp(a));
      }
      buffer[n] = std::log(entry.probability) + log_t;
      terms_max = std::max(terms_max, buffer[n]);
      ++n;
    }
    const double missed = 1.0 - in_view;
    if (missed > 1e-300) {
      buffer[n] = std::log(missed);
      terms_max = std::max(terms_max, buffer[n]);
      ++n;
    }
    if (n == 0 || terms_max == kNegInf) {
      increments[c] = 0.0;
      continue;
    }
    double sum = 0.0;
    for (int i = 0; i < n; ++i) sum += std::exp(buffer[i] - terms_max);
    increments[c] = terms_max + std::log(sum);
  }
}

void OccupancyFilter::apply(const Measurement& measurement, HeldRow* rows) {
  for (size_t r = 0; r < measurement.cells.size(); ++r) rows[r].overwritten = log_odds_[measurement.cells[r]];
  if (isOperatorObservation(measurement)) {
    // The operator's report about this one cell: likelihood ratio c / (1 - c).
    const int cell = measurement.cells[0];
    log_odds_[cell] =
        std::clamp(log_odds_[cell] + operatorLogLikelihoodRatio(measurement), -kMaxLogOdds, kMaxLogOdds);
    return;
  }
  computeIncrements(measurement, &increment_scratch_);
  const std::vector<double>& increments = increment_scratch_;
  for (size_t r = 0; r < increments.size(); ++r) {
    const int cell = measurement.cells[r];
    log_odds_[cell] = std::clamp(log_odds_[cell] + increments[r], -kMaxLogOdds, kMaxLogOdds);
  }
}

Measurement OccupancyFilter::heldMeasurementAt(size_t index) const {
  const Held& held = held_[index];
  Measurement m;
  m.sequence = held.key.sequence;
  m.agent_id = held.key.agent_id;
  m.action = held.action;
  bool occluded = false;
  for (int r = 0; r < held.rows; ++r) {
    const HeldRow& row = held_rows_[held.first_row + r];
    m.cells.push_back(row.cell);
    m.y.push_back(row.y);
    m.ranges.push_back(row.range);
    occluded = occluded || row.visibility < 1.0;
  }
  if (occluded) {
    for (int r = 0; r < held.rows; ++r) m.visibility.push_back(held_rows_[held.first_row + r].visibility);
  }
  return m;
}

void OccupancyFilter::setAgentRowModels(const std::vector<std::pair<int, OccupancyParams>>& models) {
  for (const auto& entry : models) {
    const std::string error = entry.second.validate();
    if (!error.empty()) throw std::invalid_argument(error);
  }
  agent_row_models_ = models;
  const double prior_log_odds = std::log(params_.prior_probability / (1.0 - params_.prior_probability));
  log_odds_.setConstant(prior_log_odds);
  for (const Held& held : held_) apply(heldMeasurement(held), &held_rows_[held.first_row]);
}

Measurement& OccupancyFilter::heldMeasurement(const Held& held) {
  Measurement& m = replay_scratch_;
  m.sequence = held.key.sequence;
  m.agent_id = held.key.agent_id;
  m.action = held.action;
  m.cells.resize(held.rows);
  m.y.resize(held.rows);
  m.ranges.resize(held.rows);
  m.visibility.resize(held.rows);
  for (int r = 0; r < held.rows; ++r) {
    const HeldRow& row = held_rows_[held.first_row + r];
    m.cells[r] = row.cell;
    m.y[r] = row.y;
    m.ranges[r] = row.range;
    m.visibility[r] = row.visibility;
  }
  return m;
}

void OccupancyFilter::integrate(const Measurement& measurement) {
  if (params_.robustness.enabled()) {
    const ValidationResult valid = validateMeasurement(measurement, grid_, 0);
    if (!valid.ok()) {
      ++refused_;
      ++refused_by_reason_[static_cast<int>(valid.error)];
      return;
    }
  }
  const CanonicalKey key = canonicalKey(measurement);
  // After every measurement that does not sort after it (equal keys: arrival order).
  const auto later = std::upper_bound(held_.begin(), held_.end(), key,
                                      [](const CanonicalKey& k, const Held& held) { return k < held.key; });
  const size_t position = static_cast<size_t>(later - held_.begin());
  // Roll back the later ones, newest first: each restores what it overwrote.
  for (size_t i = held_.size(); i > position; --i) {
    const Held& undone = held_[i - 1];
    for (int r = undone.rows; r > 0; --r) {
      const HeldRow& row = held_rows_[undone.first_row + r - 1];
      log_odds_[row.cell] = row.overwritten;
    }
  }
  const Held added{key, measurement.action, held_rows_.size(), static_cast<int>(measurement.cells.size())};
  for (size_t r = 0; r < measurement.cells.size(); ++r) {
    held_rows_.push_back({measurement.cells[r], measurement.y[r], measurement.ranges[r], rowVisibility(measurement, r), 0.0});
  }
  held_.insert(held_.begin() + static_cast<std::ptrdiff_t>(position), added);
  apply(measurement, &held_rows_[added.first_row]);
  for (size_t i = position + 1; i < held_.size(); ++i) {
    apply(heldMeasurement(held_[i]), &held_rows_[held_[i].first_row]);
  }
  reintegrated_ += static_cast<long long>(held_.size() - position - 1);
  ++integrated_;
}

}  // namespace unik
