#include "unik_search/core/planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Cholesky>

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace unik {

std::string PlanningParams::validate() const {
  if (!(travel_penalty >= 0.0) || !std::isfinite(travel_penalty)) {
    return "travel_penalty must be >= 0";
  }
  if (!std::isfinite(max_travel_cells)) return "max_travel_cells must be finite";
  return {};
}

const char* toString(LookaheadNoise mode) {
  return mode == LookaheadNoise::kDetectionOnly ? "detection_only" : "sample_detections";
}

bool parseLookaheadNoise(const std::string& text, LookaheadNoise* out) {
  if (text == "detection_only") {
    *out = LookaheadNoise::kDetectionOnly;
  } else if (text == "sample_detections") {
    *out = LookaheadNoise::kSampleDetections;
  } else {
    return false;
  }
  return true;
}

std::string TsUnikParams::validate() const { return planning.validate(); }

SensingAction randomAction(const ActionSet& actions, Rng& rng) {
  const std::vector<int>& ids = actions.feasibleIds();
  if (ids.empty()) throw std::runtime_error("no feasible sensing action on this grid");
  return SensingAction::fromId(ids[rng.uniformInt(ids.size())]);
}

SensingAction randomAction(const ActionSet& actions, const PlanningParams& params, Rng& rng) {
  if (params.excluded_cells.empty()) return randomAction(actions, rng);
  std::vector<int> allowed;
  for (int id : actions.feasibleIds()) {
    if (!params.excludes(SensingAction::fromId(id).cell)) allowed.push_back(id);
  }
  if (allowed.empty()) throw std::runtime_error("every feasible sensing action stands in an excluded cell");
  return SensingAction::fromId(allowed[rng.uniformInt(allowed.size())]);
}

Decision selectAction(const ActionSet& actions, const std::vector<double>& rewards,
                      int current_cell, const PlanningParams& params, Rng& rng) {
  const std::vector<int>& ids = actions.feasibleIds();
  const GridGeometry& grid = actions.grid();
  const bool located = grid.containsIndex(current_cell);
  std::vector<double> distance(ids.size(), 0.0);
  std::vector<bool> reachable(ids.size(), true);
  if (!params.excluded_cells.empty()) {
    for (size_t i = 0; i < ids.size(); ++i) reachable[i] = !params.excludes(SensingAction::fromId(ids[i]).cell);
  }
  if (located) {
    const CellCoord here = grid.coord(current_cell);
    for (size_t i = 0; i < ids.size(); ++i) {
      const CellCoord there = grid.coord(SensingAction::fromId(ids[i]).cell);
      distance[i] = std::hypot(double(there.x - here.x), double(there.y - here.y));
      if (params.max_travel_cells > 0.0 && distance[i] > params.max_travel_cells + 1e-9) reachable[i] = false;
    }
  }
  double mean_abs_reward = 0.0;
  double mean_distance = 0.0;
  int count = 0;
  for (size_t i = 0; i < ids.size(); ++i) {
    if (!reachable[i]) continue;
    mean_abs_reward += std::abs(rewards[i]);
    mean_distance += distance[i];
    ++count;
  }
  if (count == 0) throw std::runtime_error("no reachable sensing action");
  mean_abs_reward /= count;
  mean_distance /= count;
  const bool penalize = located && params.travel_penalty > 0.0;

  Decision decision;
  decision.candidates = count;
  double best = -std::numeric_limits<double>::infinity();
  int ties = 0;
  size_t chosen = 0;
  for (size_t i = 0; i < ids.size(); ++i) {
    if (!reachable[i]) continue;
    double score = rewards[i];
    if (penalize) {
      if (mean_abs_reward > 0.0) score /= mean_abs_reward;
      if (mean_distance > 0.0) score -= params.travel_penalty * distance[i] / mean_distance;
    }
    if (score > best) {
      best = score;
      chosen = i;
      ties = 1;
    } else if (score == best) {
      // Reservoir sampling: each of the tied actions wins with probability 1/ties.
      ++ties;
      if (rng.uniformInt(ties) == 0) chosen = i;
    }
  }
  decision.action = SensingAction::fromId(ids[chosen]);
  decision.score = best;
  return decision;
}

namespace {


struct SharedTerms {
  const std::vector<double>* band_p;
  const std::vector<double>* band_p2;
  const Eigen::VectorXd* sample;
  const Eigen::VectorXd* d;       // beta_tilde - beta_hat
  const Eigen::VectorXd* p_d;     // P d
  const Eigen::VectorXd* p_mean;  // P beta_hat
  double d_norm2;
  double mean_norm2;
  const UnikParams* unik;
  LookaheadNoise lookahead;
};

// Actions evaluated together, one per SIMD lane: every step below is the
// same scalar algorithm on kLanes independent Q x Q problems, written on
// lane vectors (Eigen packets), so it vectorizes without shuffles.
constexpr int kLanes = TsUnikPlanner::kSimdLanes;
using Lanes = Eigen::Array<double, kLanes, 1>;
using LaneVector = std::vector<Lanes, Eigen::aligned_allocator<Lanes>>;

struct LaneWorkspace {
  LaneVector s;   // S, then -S^-1 after the sweeps (full, row-major)
  LaneVector g;   // G = (P^2)_FF (full)
  LaneVector zd;  // -S^-1 with columns scaled by sigma^2
  LaneVector col, d_f, pd_f, pm_f, var, u;
  void resize(int q) {
    const size_t square = static_cast<size_t>(q) * q;
    s.resize(square);
    g.resize(square);
    zd.resize(square);
    for (auto* v : {&col, &d_f, &pd_f, &pm_f, &var, &u}) v->resize(q);
  }
};

struct LaneInput {
  const std::vector<FovCell>* rows;
  const double* variances;  // sigma^2 per row
  const size_t* field_start;  // per row: its location field in `fields`
};

// Reward terms of up to kLanes actions with the same field-of-view size q.
// For each: S = P_FF + Sigma_z + lambda I is inverted by Gauss-Jordan sweeps
// (Goodnight's sweep operator, stable for SPD matrices; on the lower
// triangle), then with Z = S^-1, u = Z d_F, T = Z G:
//   u^T G u, tr(Z G Z Sigma_z) = sum_a sigma_a^2 (T Z)_aa + sum_loc sigma_ab (T Z)_ab.
template <typename SwapEntry>
void evaluateLanes(const LaneInput* input, int lanes, int q, const uint32_t* lane_pairs,
                   const std::vector<SwapEntry>& fields,
                   const SharedTerms& t, LaneWorkspace& w, RewardTerms* out) {
  w.resize(q);
  const std::vector<double>& band_p = *t.band_p;
  const std::vector<double>& band_p2 = *t.band_p2;
  const size_t qq = static_cast<size_t>(q);
  Lanes* s = w.s.data();
  Lanes* g = w.g.data();
  struct Entry {  // a location term: lane, (a, b), value, a >= b
    int lane, a, b;
    double value;
  };
  std::vector<Entry> location;
  const bool lookahead_fields = t.lookahead == LookaheadNoise::kSampleDetections && t.unik->model_location;
  const LaneInput* lane_in[kLanes];
  if (lanes < 1 || lanes > kLanes) throw std::logic_error("TS-UnIK: a lane group of " + std::to_string(lanes));
  for (int lane = 0; lane < kLanes; ++lane) lane_in[lane] = &input[std::min(lane, lanes - 1)];
  // Gather the lower triangles of P_FF and G, one lane vector per entry.
  const uint32_t* pair = lane_pairs;
  for (int i = 0; i < q; ++i) {
    for (int j = 0; j <= i; ++j, pair += kLanes) {
      const size_t k = i * qq + j;
#if defined(__AVX512F__)
      const __m256i idx = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(pair));
      _mm512_storeu_pd(s[k].data(), _mm512_i32gather_pd(idx, band_p.data(), 8));
      _mm512_storeu_pd(g[k].data(), _mm512_i32gather_pd(idx, band_p2.data(), 8));
#else
      for (int lane = 0; lane < kLanes; ++lane) {
        s[k][lane] = band_p[pair[lane]];
        g[k][lane] = band_p2[pair[lane]];
      }
#endif
    }
  }
  for (int lane = 0; lane < kLanes; ++lane) {
    const LaneInput& in = *lane_in[lane];  // padding lanes repeat the last action
    const std::vector<FovCell>& rows = *in.rows;
    for (int i = 0; i < q; ++i) {
      const int c = rows[i].cell;
      s[i * qq + i][lane] += in.variances[i] + t.unik->regularization;
      w.var[i][lane] = in.variances[i];
      w.d_f[i][lane] = (*t.d)[c];
      w.pd_f[i][lane] = (*t.p_d)[c];
      w.pm_f[i][lane] = (*t.p_mean)[c];
    }
    if (!lookahead_fields || lane >= lanes) continue;
    // Table I terms of every row where the sample crosses c_thr.
    for (int o = 0; o < q; ++o) {
      if (!((*t.sample)[rows[o].cell] >= t.unik->detection_threshold)) continue;
      for (size_t e = in.field_start[o]; e < in.field_start[o + 1]; ++e) {
        const int r = fields[e].row;
        const double p = fields[e].probability;
        const int hi = std::max(o, r);
        const int lo = std::min(o, r);
        s[o * qq + o][lane] += p;
        s[r * qq + r][lane] += p;
        s[hi * qq + lo][lane] -= p;
        location.push_back({lane, o, o, p});
        location.push_back({lane, r, r, p});
        location.push_back({lane, hi, lo, -2.0 * p});  // both (o, r) and (r, o)
      }
    }
  }
  for (int i = 0; i < q; ++i) {
    if (!(s[i * qq + i].minCoeff() > 0.0)) {
      throw std::runtime_error("TS-UnIK: innovation covariance is not positive definite");
    }
  }
  // Sweeps on the lower triangle: afterwards it holds -S^-1.
  Lanes* col = w.col.data();
  for (int k = 0; k < q; ++k) {
    const Lanes inv = s[k * qq + k].inverse();
    for (int i = 0; i < q; ++i) col[i] = i >= k ? s[i * qq + k] : s[k * qq + i];
    for (int i = 0; i < q; ++i) {
      const Lanes scaled = col[i] * inv;
      Lanes* row = s + i * qq;
      for (int j = 0; j <= i; ++j) row[j] -= scaled * col[j];
    }
    for (int i = 0; i < q; ++i) {
      const Lanes v = col[i] * inv;
      if (i >= k) {
        s[i * qq + k] = v;
      } else {
        s[k * qq + i] = v;
      }
    }
    s[k * qq + k] = -inv;
  }
  // Mirror -Z and G to full matrices so every product below reads rows.
  for (int i = 0; i < q; ++i) {
    for (int j = 0; j < i; ++j) {
      s[j * qq + i] = s[i * qq + j];
      g[j * qq + i] = g[i * qq + j];
    }
  }
  Lanes u_g_u = Lanes::Zero();
  Lanes pd_u = Lanes::Zero();
  Lanes pm_u = Lanes::Zero();
  Lanes trace = Lanes::Zero();
  for (int i = 0; i < q; ++i) w.u[i].setZero();  // u = Z d_F, as column sweeps
  for (int j = 0; j < q; ++j) {
    const Lanes& dj = w.d_f[j];
    const Lanes* z_col = s + j * qq;  // Z symmetric: column j = row j
    for (int i = 0; i < q; ++i) w.u[i] -= z_col[i] * dj;
  }
  for (int i = 0; i < q; ++i) {
    Lanes gu = Lanes::Zero();
    const Lanes* g_i = g + i * qq;
    for (int c = 0; c < q; ++c) gu += g_i[c] * w.u[c];
    u_g_u += w.u[i] * gu;
    pd_u += w.pd_f[i] * w.u[i];
    pm_u += w.pm_f[i] * w.u[i];
  }
  if (location.empty()) {
    // tr(Z G Z D) = <G, Z D Z> with M = Z D Z = sum_a sigma_a^2 z_a z_a^T:
    // only M's lower triangle, never stored (half the work of T = Z G).
    // zd holds the rows of -Z scaled by sigma^2 (w.s holds -Z).
    LaneVector& zd = w.zd;
    for (int i = 0; i < q; ++i) {
      for (int a = 0; a < q; ++a) zd[i * qq + a] = s[i * qq + a] * w.var[a];
    }
    for (int i = 0; i < q; ++i) {
      const Lanes* zd_i = zd.data() + i * qq;
      const Lanes* g_i = g + i * qq;
      int j = 0;
      for (; j + 4 <= i; j += 4) {  // four columns at a time hide the FMA latency
        const Lanes* z0 = s + j * qq;
        const Lanes* z1 = z0 + qq;
        const Lanes* z2 = z1 + qq;
        const Lanes* z3 = z2 + qq;
        Lanes m0 = Lanes::Zero();
        Lanes m1 = Lanes::Zero();
        Lanes m2 = Lanes::Zero();
        Lanes m3 = Lanes::Zero();
        for (int a = 0; a < q; ++a) {
          const Lanes& x = zd_i[a];
          m0 += x * z0[a];
          m1 += x * z1[a];
          m2 += x * z2[a];
          m3 += x * z3[a];
        }
        trace += 2.0 * (g_i[j] * m0 + g_i[j + 1] * m1 + g_i[j + 2] * m2 + g_i[j + 3] * m3);
      }
      for (; j <= i; ++j) {
        const Lanes* z_j = s + j * qq;
        Lanes m = Lanes::Zero();
        for (int a = 0; a < q; ++a) m += zd_i[a] * z_j[a];
        trace += (j == i ? 1.0 : 2.0) * g_i[j] * m;
      }
    }
  } else {
    std::vector<Lanes, Eigen::aligned_allocator<Lanes>> t_row(qq);
    for (int i = 0; i < q; ++i) {
      // Row i of T = Z G (G symmetric: T_ij = sum_c Z_ic G_jc).
      // Four columns at a time: independent accumulators hide the FMA latency.
      const Lanes* z_row = s + i * qq;
      int j = 0;
      for (; j + 4 <= q; j += 4) {
        const Lanes* g0 = g + j * qq;
        const Lanes* g1 = g0 + qq;
        const Lanes* g2 = g1 + qq;
        const Lanes* g3 = g2 + qq;
        Lanes acc0 = Lanes::Zero();
        Lanes acc1 = Lanes::Zero();
        Lanes acc2 = Lanes::Zero();
        Lanes acc3 = Lanes::Zero();
        for (int c = 0; c < q; ++c) {
          const Lanes& z = z_row[c];
          acc0 -= z * g0[c];
          acc1 -= z * g1[c];
          acc2 -= z * g2[c];
          acc3 -= z * g3[c];
        }
        t_row[j] = acc0;
        t_row[j + 1] = acc1;
        t_row[j + 2] = acc2;
        t_row[j + 3] = acc3;
      }
      for (; j < q; ++j) {
        const Lanes* g_row = g + j * qq;
        Lanes acc = Lanes::Zero();
        for (int c = 0; c < q; ++c) acc -= z_row[c] * g_row[c];
        t_row[j] = acc;
      }
      // (T Z)_ii = sum_c T_ic Z_ci; Z symmetric so Z_ci = Z_ic.
      Lanes diag = Lanes::Zero();
      for (int c = 0; c < q; ++c) diag -= t_row[c] * z_row[c];
      trace += w.var[i] * diag;
      for (const Entry& e : location) {
        if (e.a != i) continue;
        const Lanes* z_b = s + e.b * qq;
        double v0 = 0.0;  // (T Z)_ab = (Z G Z)_ab, two chains
        double v1 = 0.0;
        int c = 0;
        for (; c + 2 <= q; c += 2) {
          v0 -= t_row[c][e.lane] * z_b[c][e.lane];
          v1 -= t_row[c + 1][e.lane] * z_b[c + 1][e.lane];
        }
        if (c < q) v0 -= t_row[c][e.lane] * z_b[c][e.lane];
        trace[e.lane] += e.value * (v0 + v1);
      }
    }
  }
  for (int lane = 0; lane < lanes; ++lane) {
    out[lane].numerator = -(t.d_norm2 - 2.0 * pd_u[lane] + u_g_u[lane] + trace[lane]);
    out[lane].denominator = t.mean_norm2 + 2.0 * pm_u[lane] + u_g_u[lane] + trace[lane];
  }
}

}  // namespace

TsUnikPlanner::TsUnikPlanner(const ActionSet& actions, const TsUnikParams& params)
    : actions_(actions), params_(params), band_(std::make_shared<CovarianceBand>(actions)) {
  const std::string error = params.validate();
  if (!error.empty()) throw std::invalid_argument("TS-UnIK parameters: " + error);
  for (int id : actions.feasibleIds()) {
    const auto& rows = actions.fov(id);
    row_start_.push_back(row_range_id_.size());
    for (const FovCell& row : rows) {
      auto it = std::find(range_values_.begin(), range_values_.end(), row.range_cells);
      if (it == range_values_.end()) it = range_values_.insert(range_values_.end(), row.range_cells);
      row_range_id_.push_back(static_cast<uint16_t>(it - range_values_.begin()));
    }
  }
  // Groups as the actions come, by FOV size; a group is closed when full,
  // the rest at the end by size.
  const std::vector<int>& ids = actions.feasibleIds();
  std::vector<std::vector<int>> pending(actions.maxFovSize() + 1);
  auto close = [&](int q) {
    std::vector<int>& group = pending[q];
    if (group.empty()) return;
    ActionGroup g;
    g.fov_size = q;
    g.actions = group;
    g.pairs_start = lane_pairs_.size();
    lane_pairs_.resize(g.pairs_start + static_cast<size_t>(q) * (q + 1) / 2 * kSimdLanes);
    for (int lane = 0; lane < kSimdLanes; ++lane) {
      const auto& rows = actions.fov(ids[group[std::min<size_t>(lane, group.size() - 1)]]);
      size_t k = 0;
      for (int i = 0; i < q; ++i) {
        for (int j = 0; j <= i; ++j, ++k) {
          const int lo = std::min(rows[i].cell, rows[j].cell);
          const int hi = std::max(rows[i].cell, rows[j].cell);
          lane_pairs_[g.pairs_start + k * kSimdLanes + lane] = static_cast<uint32_t>(band_->index(lo, hi));
        }
      }
    }
    groups_.push_back(std::move(g));
    group.clear();
  };
  for (size_t a = 0; a < ids.size(); ++a) {
    const int q = static_cast<int>(actions.fov(ids[a]).size());
    pending[q].push_back(static_cast<int>(a));
    if (static_cast<int>(pending[q].size()) == kSimdLanes) close(q);
  }
  for (int q = 0; q <= actions.maxFovSize(); ++q) close(q);
}

Eigen::VectorXd TsUnikPlanner::samplePosterior(const UnikFilter& belief, Rng& rng) {
  const int m = static_cast<int>(belief.meanRef().size());
  Eigen::VectorXd noise(m);
  for (int i = 0; i < m; ++i) noise[i] = rng.normal();
  if (belief.params().keep_square_root) return belief.meanRef() + belief.squareRoot() * noise;
  const Eigen::LLT<Eigen::MatrixXd> llt(belief.covariance());
  if (llt.info() == Eigen::Success) return belief.meanRef() + llt.matrixL() * noise;
  // P = T^T L D L^T T (pivoted, tolerates a semi-definite P); sample
  // beta_hat + T^T L D^1/2 noise.
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(belief.covariance());
  const Eigen::VectorXd scaled = ldlt.vectorD().cwiseMax(0.0).cwiseSqrt().cwiseProduct(noise);
  Eigen::VectorXd correlated = ldlt.matrixL() * scaled;
  correlated = ldlt.transpositionsP().transpose() * correlated;
  return belief.meanRef() + correlated;
}

void TsUnikPlanner::prepareModel(const UnikParams& model) const {
  const auto same = [&](const UnikParams& a) {
    return a.detection.coefficient == model.detection.coefficient &&
           a.detection.exponent == model.detection.exponent &&
           a.range_dependent_variance == model.range_dependent_variance &&
           a.constant_variance == model.constant_variance && a.model_location == model.model_location &&
           a.detection_threshold == model.detection_threshold &&
           a.field_radial_cells == model.field_radial_cells && a.field_angular_deg == model.field_angular_deg &&
           a.swap_weighting == model.swap_weighting && a.swap_radial_sigma_cells == model.swap_radial_sigma_cells;
  };
  if (model_ready_ && same(model_)) return;
  model_ = model;
  row_variance_.assign(row_range_id_.size(), 0.0);
  field_start_.assign(row_range_id_.size() + 1, 0);
  field_entries_.clear();
  const std::vector<int>& ids = actions_.feasibleIds();
  std::vector<double> y;
  for (size_t a = 0; a < ids.size(); ++a) {
    const std::vector<FovCell>& rows = actions_.fov(ids[a]);
    y.assign(rows.size(), 0.0);
    for (size_t o = 0; o < rows.size(); ++o) {
      const size_t r = row_start_[a] + o;
      row_variance_[r] = detectionVariance(rows[o], model);
      field_start_[r] = field_entries_.size();
      // The field row o opens when it alone crosses c_thr.
      y[o] = 1.0;
      for (const LocationField& field : locationFields(rows, y, model)) {
        for (size_t i = 0; i < field.rows.size(); ++i) {
          if (field.rows[i] != field.observed_row) field_entries_.push_back({field.rows[i], field.probability[i]});
        }
      }
      y[o] = 0.0;
    }
  }
  field_start_.back() = field_entries_.size();
  model_ready_ = true;
}

std::vector<RewardTerms> TsUnikPlanner::rewards(const UnikFilter& belief,
                                                const Eigen::VectorXd& sample) const {
  const Eigen::VectorXd& mean = belief.meanRef();
  const UnikParams& unik = belief.params();
  if (belief.grid().cellCount() != actions_.grid().cellCount()) {
    throw std::invalid_argument("TS-UnIK: belief and action set have different grids");
  }
  // Shared by every action of this decision: P d, P beta_hat and the band of
  // P and P^2, with d = beta_tilde - beta_hat. Then per action (F its FOV
  // cells, u = S^-1 d_F, G = (P^2)_FF = (P X^T)^T (P X^T)):
  //   E||beta_tilde - beta_hat_t||^2 = ||(I - K X) d||^2 + tr(K Sigma_z K^T)
  //     = ||d||^2 - 2 (P d)_F^T u + u^T G u + tr(S^-1 G S^-1 Sigma_z)
  //   E||beta_hat_t||^2 = ||beta_hat + K X d||^2 + tr(K Sigma_z K^T)
  //     = ||beta_hat||^2 + 2 (P beta_hat)_F^T u + u^T G u + tr(...)
  // Only P's lower triangle is read unless P^2 must be formed here.
  const Eigen::MatrixXd& p_lower = belief.covarianceLower();
  std::vector<double> band_p;
  band_->gather(p_lower, &band_p);
  std::vector<double> formed_p2;
  const std::vector<double>* band_p2_ptr = belief.squaredBand(*band_);
  if (band_p2_ptr == nullptr) {
    band_->square(belief.covariance(), &formed_p2);
    band_p2_ptr = &formed_p2;
  }
  const std::vector<double>& band_p2 = *band_p2_ptr;
  const Eigen::VectorXd d = sample - mean;
  Eigen::MatrixXd both(mean.size(), 2);
  both.col(0) = d;
  both.col(1) = mean;
  const Eigen::MatrixXd p_both = p_lower.selfadjointView<Eigen::Lower>() * both;
  const Eigen::VectorXd p_d = p_both.col(0);
  const Eigen::VectorXd p_mean = p_both.col(1);
  const SharedTerms shared{&band_p, &band_p2, &sample, &d, &p_d, &p_mean, d.squaredNorm(), mean.squaredNorm(),
                           &unik, params_.lookahead};

  prepareModel(unik);
  const std::vector<int>& ids = actions_.feasibleIds();
  std::vector<RewardTerms> out(ids.size());
  LaneWorkspace workspace;
  LaneInput lane_input[kLanes];
  RewardTerms lane_out[kLanes];
  for (const ActionGroup& group : groups_) {
    for (size_t lane = 0; lane < group.actions.size(); ++lane) {
      const size_t a = static_cast<size_t>(group.actions[lane]);
      lane_input[lane] = {&actions_.fov(ids[a]), row_variance_.data() + row_start_[a],
                          field_start_.data() + row_start_[a]};
    }
    evaluateLanes(lane_input, static_cast<int>(group.actions.size()), group.fov_size,
                  lane_pairs_.data() + group.pairs_start, field_entries_, shared, workspace, lane_out);
    for (size_t lane = 0; lane < group.actions.size(); ++lane) out[group.actions[lane]] = lane_out[lane];
  }
  return out;
}

Decision TsUnikPlanner::decide(const UnikFilter& belief, int current_cell, Rng& rng) const {
  const Eigen::VectorXd sample = samplePosterior(belief, rng);
  const std::vector<RewardTerms> terms = rewards(belief, sample);
  std::vector<double> reward(terms.size());
  for (size_t i = 0; i < terms.size(); ++i) reward[i] = terms[i].reward();
  return selectAction(actions_, reward, current_cell, params_.planning, rng);
}

NatsTsPlanner::NatsTsPlanner(const ActionSet& actions, const NatsTsParams& params)
    : actions_(actions), params_(params) {
  const std::string error = params.planning.validate();
  if (!error.empty()) throw std::invalid_argument("NATS-TS parameters: " + error);
}

Eigen::VectorXd NatsTsPlanner::sample(const NatsEstimator& belief, Rng& rng) const {
  const NatsPosterior& post = belief.posterior();
  const int m = static_cast<int>(post.mean.size());
  Eigen::VectorXd draw(m);
  for (int i = 0; i < m; ++i) {
    draw[i] = std::max(0.0, post.mean[i] + std::sqrt(post.variance[i]) * rng.normal());
  }
  const double threshold = draw.maxCoeff() / 2.0;
  Eigen::VectorXd binary = Eigen::VectorXd::Zero(m);
  for (int i = 0; i < m; ++i) {
    if (draw[i] > threshold) binary[i] = params_.signal;
  }
  return binary;
}

std::vector<double> NatsTsPlanner::losses(const NatsEstimator& belief,
                                          const Eigen::VectorXd& sample) const {
  const NatsPosterior& post = belief.posterior();
  const Eigen::VectorXd& precision = belief.precisionSum();
  const Eigen::VectorXd& weighted = belief.weightedSum();
  const DetectionNoiseModel& detection = belief.params().detection;
  const int m = static_cast<int>(post.mean.size());
  // numpy's round() rounds half to even, as nearbyint does by default.
  auto rounded = [](double v) { return std::nearbyint(v); };

  const double sample_threshold = sample.maxCoeff() / 2.0;
  std::vector<bool> truth(m);
  std::vector<double> ones;   // rounded means of cells the sample calls targets
  std::vector<double> zeros;  // and of the others, both sorted
  double base_l1 = 0.0;
  for (int i = 0; i < m; ++i) {
    truth[i] = rounded(sample[i]) > sample_threshold;
    (truth[i] ? ones : zeros).push_back(rounded(post.mean[i]));
    base_l1 += std::abs(post.mean[i] - sample[i]);
  }
  std::sort(ones.begin(), ones.end());
  std::sort(zeros.begin(), zeros.end());
  // Cells whose estimate disagrees with the sample at threshold thr, over all
  // cells with the current means.
  auto mismatches_all = [&](double thr) {
    const long ones_below = std::upper_bound(ones.begin(), ones.end(), thr) - ones.begin();
    const long zeros_above = zeros.end() - std::upper_bound(zeros.begin(), zeros.end(), thr);
    return ones_below + zeros_above;
  };
  // The largest current means, enough to find the maximum outside any FOV.
  std::vector<int> order(m);
  for (int i = 0; i < m; ++i) order[i] = i;
  const int top = std::min(m, actions_.maxFovSize() + 1);
  std::partial_sort(order.begin(), order.begin() + top, order.end(),
                    [&](int a, int b) { return post.mean[a] > post.mean[b]; });

  const std::vector<int>& ids = actions_.feasibleIds();
  std::vector<double> out(ids.size());
  std::vector<int> stamp(m, -1);
  std::vector<double> updated;
  for (size_t a = 0; a < ids.size(); ++a) {
    const std::vector<FovCell>& rows = actions_.fov(ids[a]);
    updated.resize(rows.size());
    double l1 = base_l1;
    double max_value = -std::numeric_limits<double>::infinity();
    for (size_t q = 0; q < rows.size(); ++q) {
      const int c = rows[q].cell;
      stamp[c] = static_cast<int>(a);
      const double variance = detection.variance(rows[q].range_cells);
      // Noiseless look-ahead observation X beta_tilde, Gamma held fixed.
      updated[q] = (weighted[c] + sample[c] / variance) /
                   (precision[c] + 1.0 / variance + 1.0 / post.gamma[c]);
      l1 += std::abs(updated[q] - sample[c]) - std::abs(post.mean[c] - sample[c]);
      max_value = std::max(max_value, updated[q]);
    }
    for (int k = 0; k < top; ++k) {
      if (stamp[order[k]] != static_cast<int>(a)) {
        max_value = std::max(max_value, post.mean[order[k]]);
        break;
      }
    }
    const double thr = max_value / 2.0;
    long wrong = mismatches_all(thr);
    for (size_t q = 0; q < rows.size(); ++q) {
      const int c = rows[q].cell;
      wrong -= (rounded(post.mean[c]) > thr) != truth[c];
      wrong += (rounded(updated[q]) > thr) != truth[c];
    }
    out[a] = l1 + (wrong > 0 ? 0.01 : 0.0);
  }
  return out;
}

Decision NatsTsPlanner::decide(const NatsEstimator& belief, int current_cell, Rng& rng) const {
  const Eigen::VectorXd beta_tilde = sample(belief, rng);
  std::vector<double> reward = losses(belief, beta_tilde);
  for (double& r : reward) r = -r;
  return selectAction(actions_, reward, current_cell, params_.planning, rng);
}

}  // namespace unik
