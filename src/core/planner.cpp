#include "unik_search/core/planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Cholesky>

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

Decision selectAction(const ActionSet& actions, const std::vector<double>& rewards,
                      int current_cell, const PlanningParams& params, Rng& rng) {
  const std::vector<int>& ids = actions.feasibleIds();
  const GridGeometry& grid = actions.grid();
  const bool located = grid.containsIndex(current_cell);
  std::vector<double> distance(ids.size(), 0.0);
  std::vector<bool> reachable(ids.size(), true);
  if (located) {
    const CellCoord here = grid.coord(current_cell);
    for (size_t i = 0; i < ids.size(); ++i) {
      const CellCoord there = grid.coord(SensingAction::fromId(ids[i]).cell);
      distance[i] = std::hypot(double(there.x - here.x), double(there.y - here.y));
      if (params.max_travel_cells > 0.0) reachable[i] = distance[i] <= params.max_travel_cells + 1e-9;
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

TsUnikPlanner::TsUnikPlanner(const ActionSet& actions, const TsUnikParams& params)
    : actions_(actions), params_(params) {
  const std::string error = params.validate();
  if (!error.empty()) throw std::invalid_argument("TS-UnIK parameters: " + error);
}

Eigen::VectorXd TsUnikPlanner::samplePosterior(const UnikFilter& belief, Rng& rng) {
  const int m = static_cast<int>(belief.meanRef().size());
  Eigen::VectorXd noise(m);
  for (int i = 0; i < m; ++i) noise[i] = rng.normal();
  if (belief.params().keep_square_root) return belief.meanRef() + belief.squareRoot() * noise;
  // P = T^T L D L^T T (pivoted, tolerates a semi-definite P); sample
  // beta_hat + T^T L D^1/2 noise.
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(belief.covariance());
  const Eigen::VectorXd scaled = ldlt.vectorD().cwiseMax(0.0).cwiseSqrt().cwiseProduct(noise);
  Eigen::VectorXd correlated = ldlt.matrixL() * scaled;
  correlated = ldlt.transpositionsP().transpose() * correlated;
  return belief.meanRef() + correlated;
}

std::vector<RewardTerms> TsUnikPlanner::rewards(const UnikFilter& belief,
                                                const Eigen::VectorXd& sample) const {
  const Eigen::MatrixXd& p = belief.covariance();
  const Eigen::VectorXd& mean = belief.meanRef();
  const UnikParams& unik = belief.params();
  // Shared by every action of this decision: P d, P beta_hat and P^2, with
  // d = beta_tilde - beta_hat. Then per action (F its FOV cells, u = S^-1 d_F,
  // G = (P^2)_FF = (P X^T)^T (P X^T)):
  //   E||beta_tilde - beta_hat_t||^2 = ||(I - K X) d||^2 + tr(K Sigma_z K^T)
  //     = ||d||^2 - 2 (P d)_F^T u + u^T G u + tr(S^-1 G S^-1 Sigma_z)
  //   E||beta_hat_t||^2 = ||beta_hat + K X d||^2 + tr(K Sigma_z K^T)
  //     = ||beta_hat||^2 + 2 (P beta_hat)_F^T u + u^T G u + tr(...)
  const Eigen::VectorXd d = sample - mean;
  const Eigen::VectorXd p_d = p * d;
  const Eigen::VectorXd p_mean = p * mean;
  const Eigen::MatrixXd p_squared = p * p;
  const double d_norm2 = d.squaredNorm();
  const double mean_norm2 = mean.squaredNorm();

  const std::vector<int>& ids = actions_.feasibleIds();
  std::vector<RewardTerms> out(ids.size());
  std::vector<double> lookahead_y;
  for (size_t a = 0; a < ids.size(); ++a) {
    const std::vector<FovCell>& rows = actions_.fov(ids[a]);
    const int q_count = static_cast<int>(rows.size());
    lookahead_y.assign(q_count, 0.0);
    if (params_.lookahead == LookaheadNoise::kSampleDetections) {
      for (int q = 0; q < q_count; ++q) lookahead_y[q] = sample[rows[q].cell];
    }
    const Eigen::MatrixXd sigma_z = noiseCovariance(rows, lookahead_y, unik);
    Eigen::MatrixXd s(q_count, q_count);
    Eigen::MatrixXd g(q_count, q_count);
    Eigen::VectorXd d_f(q_count);
    Eigen::VectorXd pd_f(q_count);
    Eigen::VectorXd pm_f(q_count);
    for (int i = 0; i < q_count; ++i) {
      const int ci = rows[i].cell;
      for (int j = 0; j < q_count; ++j) {
        s(i, j) = p(ci, rows[j].cell);
        g(i, j) = p_squared(ci, rows[j].cell);
      }
      d_f[i] = d[ci];
      pd_f[i] = p_d[ci];
      pm_f[i] = p_mean[ci];
    }
    s += sigma_z;
    s.diagonal().array() += unik.regularization;
    const Eigen::LLT<Eigen::MatrixXd> llt(s);
    const Eigen::VectorXd u = llt.solve(d_f);
    const double u_g_u = u.dot(g * u);
    // tr(S^-1 G S^-1 Sigma) = <L^-1 G L^-T, L^-1 Sigma L^-T> (Frobenius).
    const auto l = llt.matrixL();
    const Eigen::MatrixXd g_half = l.solve(g);
    const Eigen::MatrixXd g_white = l.solve(g_half.transpose());
    const Eigen::MatrixXd sigma_half = l.solve(sigma_z);
    const Eigen::MatrixXd sigma_white = l.solve(sigma_half.transpose());
    const double trace = g_white.cwiseProduct(sigma_white).sum();
    out[a].numerator = -(d_norm2 - 2.0 * pd_f.dot(u) + u_g_u + trace);
    out[a].denominator = mean_norm2 + 2.0 * pm_f.dot(u) + u_g_u + trace;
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
