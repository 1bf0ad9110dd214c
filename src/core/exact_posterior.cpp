#include "unik_search/core/exact_posterior.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <unordered_map>

#include "unik_search/core/operator_observation.hpp"

namespace unik {

namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();
constexpr int kMaxTargetsLimit = 4;  // view rows are packed 16 bits each into a 64-bit key

// 8-point Gauss-Legendre on [-1, 1]: the positive nodes and their weights.
constexpr double kLegendre[4][2] = {
    {0.96028985649753629, 0.10122853629037618},
    {0.79666647741362684, 0.22238103445337445},
    {0.52553240991632899, 0.31370664587788738},
    {0.18343464249564981, 0.36268378337836199},
};

// log(sum exp(values)) of `count` entries; -inf when all are -inf.
double logSumExp(const double* values, int count) {
  double top = kNegInf;
  for (int i = 0; i < count; ++i) top = std::max(top, values[i]);
  if (top == kNegInf) return kNegInf;
  double sum = 0.0;
  for (int i = 0; i < count; ++i) sum += std::exp(values[i] - top);
  return top + std::log(sum);
}

// The log-density of |n|, n ~ N(0, variance), at distance d >= 0. The
// filter has its own (halfNormalLogDensity); this model is kept apart from the
// filter's code on purpose (it is the filter's reference).
double logHalfNormal(double d, double variance) {
  return std::log(2.0) - 0.5 * std::log(2.0 * M_PI * variance) - d * d / (2.0 * variance);
}

// P(N(mean, sigma^2) in [a, b]) from the side that keeps precision.
double normalIntervalMass(double a, double b, double mean, double sigma) {
  const double s = sigma * std::sqrt(2.0);
  const double za = (a - mean) / s;
  const double zb = (b - mean) / s;
  if (za >= 0.0) return 0.5 * (std::erfc(za) - std::erfc(zb));
  if (zb <= 0.0) return 0.5 * (std::erfc(-zb) - std::erfc(-za));
  return 1.0 - 0.5 * std::erfc(-za) - 0.5 * std::erfc(zb);
}

}  // namespace

// The per-range probabilities a reading's likelihood needs (none depends on y).
struct ExactRowModel {
  double target_variance = 0.0;
  double empty_variance = 0.0;
  double log_norm_target = 0.0;     // truncated: log P(|n_1| <= 1); clipped: 0
  double log_norm_empty = 0.0;
  double log_censored_target = 0.0;  // log P(y < c | 1): |n_1| > 1 - c
  double log_censored_empty = 0.0;   // log P(y < c | 0): |n_0| < c
  double log_clip_target = 0.0;      // clipped: log P(|n_1| >= 1), the mass at y = 0
  double log_clip_empty = 0.0;       // clipped: log P(|n_0| >= 1), the mass at y = 1
};

namespace {

ExactRowModel rowModelAt(double range_cells, const OccupancyParams& model, DetectionNoiseShape shape) {
  ExactRowModel r;
  r.target_variance = model.target_detection.variance(range_cells);
  r.empty_variance = model.empty_detection.variance(range_cells);
  const double inf = std::numeric_limits<double>::infinity();
  const bool truncated = shape == DetectionNoiseShape::kTruncated;
  if (truncated) {
    r.log_norm_target = logHalfNormalMassByQuadrature(0.0, 1.0, r.target_variance);
    r.log_norm_empty = logHalfNormalMassByQuadrature(0.0, 1.0, r.empty_variance);
  } else {
    r.log_clip_target = logHalfNormalMassByQuadrature(1.0, inf, r.target_variance);
    r.log_clip_empty = logHalfNormalMassByQuadrature(1.0, inf, r.empty_variance);
  }
  const double c = model.report_threshold;
  if (c > 0.0) {
    r.log_censored_target =
        logHalfNormalMassByQuadrature(1.0 - c, truncated ? 1.0 : inf, r.target_variance) - r.log_norm_target;
    r.log_censored_empty = logHalfNormalMassByQuadrature(0.0, c, r.empty_variance) - r.log_norm_empty;
  }
  return r;
}

RowLogLikelihood rowLogLikelihoodOf(double y, const ExactRowModel& r, double report_threshold, DetectionNoiseShape shape) {
  if (report_threshold > 0.0 && y < report_threshold) {
    // Reported as 0: the probability of any reading below the threshold.
    return {r.log_censored_empty, r.log_censored_target};
  }
  if (shape == DetectionNoiseShape::kClipped) {
    // Clipping puts a point mass at 0 (targets) and 1 (empty cells); there the
    // other label's density carries probability 0.
    if (y <= 0.0) return {kNegInf, r.log_clip_target};
    if (y >= 1.0) return {r.log_clip_empty, kNegInf};
  }
  return {logHalfNormal(y, r.empty_variance) - r.log_norm_empty,
          logHalfNormal(1.0 - y, r.target_variance) - r.log_norm_target};
}

}  // namespace

double logHalfNormalMassByQuadrature(double a, double b, double variance) {
  if (!(b > a)) return kNegInf;
  const double sigma = std::sqrt(variance);
  // Beyond a + 40 sigma the integrand is below exp(-800) of its value at a.
  const double upper = std::min(b, a + 40.0 * sigma);
  // The integrand relative to its value at a: exp(-(x^2 - a^2) / (2 variance)) <= 1.
  const int panels = std::max(1, static_cast<int>(std::ceil((upper - a) / (sigma / 8.0))));
  const double h = (upper - a) / panels;
  double sum = 0.0;
  for (int p = 0; p < panels; ++p) {
    const double mid = a + (p + 0.5) * h;
    for (const auto& node : kLegendre) {
      for (double sign : {-1.0, 1.0}) {
        const double x = mid + sign * node[0] * 0.5 * h;
        sum += node[1] * std::exp(-(x - a) * (x + a) / (2.0 * variance));
      }
    }
  }
  sum *= 0.5 * h;
  return std::log(sum) - a * a / (2.0 * variance) + std::log(2.0) - 0.5 * std::log(2.0 * M_PI * variance);
}

double halfNormalMassByQuadrature(double a, double b, double variance) {
  return std::exp(logHalfNormalMassByQuadrature(a, b, variance));
}

RowLogLikelihood exactRowLogLikelihood(double y, double range_cells, const OccupancyParams& model,
                                       DetectionNoiseShape shape) {
  return rowLogLikelihoodOf(y, rowModelAt(range_cells, model, shape), model.report_threshold, shape);
}

ExactLanding exactLanding(int dx, int dy, double radial_sigma_cells) {
  ExactLanding out;
  const double range = std::hypot(static_cast<double>(dx), static_cast<double>(dy));
  if (range <= 0.0) return out;
  // The simulator's landing rule (perceivedLabels), robot at its cell centre:
  // the offset of the cell holding centre + (s / range) (dx, dy).
  auto cellAt = [&](double s) {
    const double scale = s / range;
    return std::make_pair(static_cast<int>(std::floor(0.5 + scale * dx)), static_cast<int>(std::floor(0.5 + scale * dy)));
  };
  if (radial_sigma_cells <= 0.0) {
    const auto [cx, cy] = cellAt(range);
    out.entries.push_back({cx, cy, 1.0});
    return out;
  }
  out.behind = normalIntervalMass(-std::numeric_limits<double>::infinity(), 0.0, range, radial_sigma_cells);
  // Perceived ranges beyond range + 12 sigma carry < 1e-32.
  const double lo = 0.0;
  const double hi = range + 12.0 * radial_sigma_cells;
  // A ray meets each (convex) cell in one interval of s: where the two ends
  // of an interval are in the same cell, so is everything between. Bisect
  // intervals whose ends differ down to adjacent doubles.
  std::vector<std::pair<std::pair<double, std::pair<int, int>>, std::pair<double, std::pair<int, int>>>> stack;
  stack.push_back({{lo, cellAt(lo)}, {hi, cellAt(hi)}});
  std::vector<std::pair<double, std::pair<int, int>>> boundaries;  // s where the cell changes, and the cell after it
  while (!stack.empty()) {
    const auto [left, right] = stack.back();
    stack.pop_back();
    if (left.second == right.second) continue;
    const double mid = 0.5 * (left.first + right.first);
    if (!(mid > left.first && mid < right.first)) {  // adjacent doubles: the boundary is found
      boundaries.push_back({right.first, right.second});
      continue;
    }
    const std::pair<double, std::pair<int, int>> middle{mid, cellAt(mid)};
    stack.push_back({middle, right});
    stack.push_back({left, middle});
  }
  std::sort(boundaries.begin(), boundaries.end());
  double start = lo;
  std::pair<int, int> cell = cellAt(lo);
  auto add = [&](double a, double b, std::pair<int, int> c) {
    const double mass = normalIntervalMass(a, b, range, radial_sigma_cells);
    if (!(mass > 0.0)) return;
    for (ExactLanding::Entry& e : out.entries) {
      if (e.dx == c.first && e.dy == c.second) {
        e.probability += mass;
        return;
      }
    }
    out.entries.push_back({c.first, c.second, mass});
  };
  for (const auto& [s, next] : boundaries) {
    add(start, s, cell);
    start = s;
    cell = next;
  }
  add(start, std::numeric_limits<double>::infinity(), cell);  // the last cell takes the far tail
  return out;
}

int64_t exactHypothesisCount(int cells, int max_targets, int64_t limit) {
  int64_t total = 0;
  long double choose = 1.0L;  // C(cells, k)
  for (int k = 0; k <= max_targets && k <= cells; ++k) {
    if (k > 0) choose = choose * (cells - k + 1) / k;
    total += static_cast<int64_t>(std::llround(choose));
    if (choose > static_cast<long double>(limit) || total > limit) return -1;
  }
  return total;
}

std::string ExactPosteriorParams::validate() const {
  if (max_targets < 1 || max_targets > kMaxTargetsLimit) {
    return "exact posterior: max targets must be in [1, " + std::to_string(kMaxTargetsLimit) + "], got " +
           std::to_string(max_targets);
  }
  if (max_hypotheses < 1) return "exact posterior: max hypotheses must be >= 1";
  return {};
}

std::string exactPosteriorFits(const GridGeometry& grid, const ExactPosteriorParams& params) {
  if (std::string e = params.validate(); !e.empty()) return e;
  if (grid.cellCount() >= (1 << 16)) return "exact posterior: at most 65535 cells, the grid has " + std::to_string(grid.cellCount());
  if (exactHypothesisCount(grid.cellCount(), params.max_targets, params.max_hypotheses) < 0) {
    return "exact posterior: a " + std::to_string(grid.width) + "x" + std::to_string(grid.height) +
           " grid with up to " + std::to_string(params.max_targets) + " targets has more than " +
           std::to_string(params.max_hypotheses) +
           " hypotheses (the memory limit); use a smaller grid or fewer targets";
  }
  return {};
}

// Everything one measurement's likelihood needs, per row.
struct ExactPosterior::RowData {
  int rows = 0;
  std::vector<double> gain;          // log p(y | lit) - log p(y | dark), or log p(y | lit) for must-lit rows
  std::vector<unsigned char> must;   // rows only a target explains (dark reading probability 0)
  int must_count = 0;
  // The outcomes of a target in row r: lit row (or -1: missed) and log probability.
  std::vector<std::vector<std::pair<int, double>>> outcomes;
};

ExactPosterior::ExactPosterior(const GridGeometry& grid, const OccupancyParams& model,
                               const ExactPosteriorParams& params)
    : grid_(grid), model_(model), params_(params) {
  if (std::string e = model.validate(); !e.empty()) throw std::invalid_argument("exact posterior: " + e);
  if (std::string e = exactPosteriorFits(grid, params); !e.empty()) throw std::invalid_argument(e);
  const int m = grid.cellCount();
  const int k_max = params.max_targets;
  auto cells = std::make_shared<std::vector<int>>();
  const int64_t count = exactHypothesisCount(m, k_max, params.max_hypotheses);
  cells->reserve(static_cast<size_t>(count) * k_max);
  log_weight_.reserve(static_cast<size_t>(count));
  // Prior of S: p^|S| (1 - p)^(M - |S|), i.e. |S| logit(p) up to a constant.
  const double logit = std::log(model.prior_probability / (1.0 - model.prior_probability));
  std::vector<int> combo;
  for (int k = 0; k <= std::min(k_max, m); ++k) {
    combo.resize(k);
    for (int i = 0; i < k; ++i) combo[i] = i;
    while (true) {
      for (int i = 0; i < k_max; ++i) cells->push_back(i < k ? combo[i] : -1);
      log_weight_.push_back(k * logit);
      // Next k-combination in lexicographic order.
      int i = k - 1;
      while (i >= 0 && combo[i] == m - k + i) --i;
      if (i < 0) break;
      ++combo[i];
      for (int j = i + 1; j < k; ++j) combo[j] = combo[j - 1] + 1;
    }
  }
  const double top = *std::max_element(log_weight_.begin(), log_weight_.end());
  for (double& w : log_weight_) w -= top;
  cells_ = std::move(cells);
  landing_cache_.resize(static_cast<size_t>(2 * grid.width - 1) * (2 * grid.height - 1));
}

std::unique_ptr<Estimator> ExactPosterior::clone() const { return std::make_unique<ExactPosterior>(*this); }

const ExactLanding& ExactPosterior::landing(int dx, int dy) const {
  const size_t slot = static_cast<size_t>(dx + grid_.width - 1) * (2 * grid_.height - 1) + (dy + grid_.height - 1);
  std::shared_ptr<const ExactLanding>& entry = landing_cache_[slot];
  if (!entry) entry = std::make_shared<const ExactLanding>(exactLanding(dx, dy, model_.location.radial_sigma_cells));
  return *entry;
}

void ExactPosterior::prepare(const Measurement& m, RowData* data) const {
  const int q = static_cast<int>(m.cells.size());
  data->rows = q;
  data->gain.assign(q, 0.0);
  data->must.assign(q, 0);
  data->must_count = 0;
  data->outcomes.assign(q, {});
  for (int r = 0; r < q; ++r) {
    // By range: the quadratures are per range, not per reading.
    auto it = row_models_.find(m.ranges[r]);
    if (it == row_models_.end()) {
      it = row_models_.emplace(m.ranges[r], std::make_shared<const ExactRowModel>(
                                                rowModelAt(m.ranges[r], model_, params_.noise_shape))).first;
    }
    const RowLogLikelihood ll = rowLogLikelihoodOf(m.y[r], *it->second, model_.report_threshold, params_.noise_shape);
    if (ll.empty == kNegInf) {
      data->must[r] = 1;
      ++data->must_count;
      data->gain[r] = ll.target;  // this row's dark term is left out of the common factor
    } else {
      data->gain[r] = ll.target - ll.empty;  // -inf where only a dark row explains y
    }
  }
  // Lit rows of a target in each row: where it lands, if that cell is a row.
  const CellCoord origin = grid_.coord(m.action.cell);
  std::unordered_map<int, int> row_of_cell;
  for (int r = 0; r < q; ++r) row_of_cell[m.cells[r]] = r;
  for (int r = 0; r < q; ++r) {
    const CellCoord c = grid_.coord(m.cells[r]);
    const ExactLanding& l = landing(c.x - origin.x, c.y - origin.y);
    double missed = l.behind;
    std::vector<std::pair<int, double>>& out = data->outcomes[r];
    // A target in row r's cell is seen with probability v_r (visibility);
    // not seen, it lights no row: one more way to be missed.
    const double visibility = rowVisibility(m, static_cast<size_t>(r));
    for (const ExactLanding::Entry& e : l.entries) {
      const int x = origin.x + e.dx;
      const int y = origin.y + e.dy;
      const auto it = grid_.contains(x, y) ? row_of_cell.find(grid_.index(x, y)) : row_of_cell.end();
      if (it == row_of_cell.end()) {
        missed += e.probability;  // off the grid or outside the field of view
      } else if (visibility < 1.0) {
        if (visibility > 0.0) out.push_back({it->second, std::log(visibility * e.probability)});
      } else {
        out.push_back({it->second, std::log(e.probability)});
      }
    }
    if (visibility < 1.0) missed = visibility * missed + (1.0 - visibility);
    if (missed > 0.0) out.push_back({-1, std::log(missed)});
  }
}

double ExactPosterior::inViewScore(const RowData& data, const int* view_rows, int count) const {
  // Every landing outcome of the `count` targets, term by term: the product
  // of their landing probabilities times exp(sum of the gains of the distinct
  // lit rows). No product of sums (which would subtract same-row terms).
  std::vector<double> terms;
  int choice[kMaxTargetsLimit] = {0};
  while (true) {
    double log_p = 0.0;
    int lit[kMaxTargetsLimit];
    int lit_count = 0;
    for (int i = 0; i < count; ++i) {
      const auto& [row, log_probability] = data.outcomes[view_rows[i]][choice[i]];
      log_p += log_probability;
      if (row >= 0 && std::find(lit, lit + lit_count, row) == lit + lit_count) lit[lit_count++] = row;
    }
    int must_lit = 0;
    double gain = 0.0;
    for (int j = 0; j < lit_count; ++j) {
      gain += data.gain[lit[j]];
      must_lit += data.must[lit[j]];
    }
    if (must_lit == data.must_count) terms.push_back(log_p + gain);
    int i = count - 1;
    while (i >= 0 && ++choice[i] == static_cast<int>(data.outcomes[view_rows[i]].size())) choice[i--] = 0;
    if (i < 0) break;
  }
  return logSumExp(terms.data(), static_cast<int>(terms.size()));
}

double ExactPosterior::logLikelihood(const Measurement& m, const std::vector<int>& cells) const {
  RowData data;
  prepare(m, &data);
  int view[kMaxTargetsLimit];
  int count = 0;
  for (int cell : cells) {
    const auto it = std::find(m.cells.begin(), m.cells.end(), cell);
    if (it == m.cells.end()) continue;
    if (count == kMaxTargetsLimit) throw std::invalid_argument("exact posterior: more than 4 targets in view");
    view[count++] = static_cast<int>(it - m.cells.begin());
  }
  if (count == 0) return data.must_count > 0 ? kNegInf : 0.0;
  return inViewScore(data, view, count);
}

void ExactPosterior::integrate(const Measurement& m) {
  ++integrated_;
  const int k_max = params_.max_targets;
  const std::vector<int>& cells = *cells_;
  const int64_t count = hypothesisCount();
  std::vector<double> updated(log_weight_);
  if (isOperatorObservation(m)) {
    // The operator's report about one cell: p(report | 1) / p(report | 0).
    const int cell = m.cells[0];
    const double ratio = operatorLogLikelihoodRatio(m);
    for (int64_t h = 0; h < count; ++h) {
      const int* s = &cells[static_cast<size_t>(h) * k_max];
      if (std::find(s, s + k_max, cell) != s + k_max) updated[h] += ratio;
    }
  } else {
    RowData data;
    prepare(m, &data);
    std::vector<int> row_of_cell(static_cast<size_t>(grid_.cellCount()), -1);
    for (size_t r = 0; r < m.cells.size(); ++r) row_of_cell[m.cells[r]] = static_cast<int>(r);
    // Hypotheses with the same targets in view share a score (16 bits per row).
    std::unordered_map<uint64_t, double> scores;
    const double nothing_in_view = data.must_count > 0 ? kNegInf : 0.0;
    for (int64_t h = 0; h < count; ++h) {
      const int* s = &cells[static_cast<size_t>(h) * k_max];
      int view[kMaxTargetsLimit];
      int in_view = 0;
      for (int i = 0; i < k_max && s[i] >= 0; ++i) {
        if (row_of_cell[s[i]] >= 0) view[in_view++] = row_of_cell[s[i]];
      }
      if (in_view == 0) {
        updated[h] += nothing_in_view;
        continue;
      }
      // Insertion sort of at most kMaxTargetsLimit rows (the key needs them ordered).
      for (int i = 1; i < in_view; ++i) {
        for (int j = i; j > 0 && view[j - 1] > view[j]; --j) std::swap(view[j - 1], view[j]);
      }
      uint64_t key = 0;
      for (int i = 0; i < in_view; ++i) key = (key << 16) | static_cast<uint64_t>(view[i] + 1);
      auto it = scores.find(key);
      if (it == scores.end()) it = scores.emplace(key, inViewScore(data, view, in_view)).first;
      updated[h] += it->second;
    }
  }
  const double top = *std::max_element(updated.begin(), updated.end());
  if (top == kNegInf) {
    ++inconsistent_;  // no hypothesis explains it: keep the posterior as it was
    return;
  }
  for (double& w : updated) w -= top;
  log_weight_.swap(updated);
}

Eigen::VectorXd ExactPosterior::mean() const {
  const int k_max = params_.max_targets;
  const std::vector<int>& cells = *cells_;
  Eigen::VectorXd marginal = Eigen::VectorXd::Zero(grid_.cellCount());
  double total = 0.0;
  for (size_t h = 0; h < log_weight_.size(); ++h) {
    const double w = std::exp(log_weight_[h]);
    total += w;
    for (int i = 0; i < k_max && cells[h * k_max + i] >= 0; ++i) marginal[cells[h * k_max + i]] += w;
  }
  return marginal / total;
}

Eigen::VectorXd ExactPosterior::varianceDiagonal() const {
  const Eigen::ArrayXd p = mean().array();
  return p * (1.0 - p);
}

std::vector<int> ExactPosterior::support() const {
  const Eigen::VectorXd p = mean();
  if (model_.support_rule == SupportRule::kMaxHalf) return estimatedSupport(p);
  std::vector<int> out;
  for (int i = 0; i < p.size(); ++i) {
    if (p[i] >= 0.5) out.push_back(i);
  }
  return out;
}

double ExactPosterior::probabilityDone() const {
  const std::vector<int> reported = support();  // sorted, as each hypothesis's cells
  const int k_max = params_.max_targets;
  const std::vector<int>& cells = *cells_;
  double total = 0.0;
  double done = 0.0;
  for (size_t h = 0; h < log_weight_.size(); ++h) {
    const double w = std::exp(log_weight_[h]);
    total += w;
    const int* s = &cells[h * k_max];
    int size = 0;
    while (size < k_max && s[size] >= 0) ++size;
    if (size == static_cast<int>(reported.size()) && std::equal(s, s + size, reported.begin())) done += w;
  }
  return done / total;
}

std::vector<int> ExactPosterior::hypothesisCells(int64_t h) const {
  std::vector<int> out;
  const int k_max = params_.max_targets;
  for (int i = 0; i < k_max; ++i) {
    const int c = (*cells_)[static_cast<size_t>(h) * k_max + i];
    if (c >= 0) out.push_back(c);
  }
  return out;
}

double ExactPosterior::hypothesisProbability(int64_t h) const {
  double total = 0.0;
  for (double w : log_weight_) total += std::exp(w);
  return std::exp(log_weight_[static_cast<size_t>(h)]) / total;
}

}  // namespace unik
