#pragma once
// Action selection: TS-UnIK (paper Algorithm 2), NATS-TS (the reference
// ActiveSearch), and uniformly random actions.
#include <string>
#include <vector>

#include <Eigen/Core>

#include <memory>

#include "unik_search/core/action.hpp"
#include "unik_search/core/covariance_band.hpp"
#include "unik_search/core/nats.hpp"
#include "unik_search/core/rng.hpp"
#include "unik_search/core/unik.hpp"

namespace unik {

struct Decision {
  SensingAction action;
  double score = 0.0;   // the winning action's score (reward, normalized when travel counts)
  int candidates = 0;   // feasible actions evaluated
};

// Common planning options.
struct PlanningParams {
  // alpha: score = reward / mean|reward| - alpha * distance / mean distance,
  // distance [cells] from the robot's cell to the action's cell (the NATS
  // reference's normalization). 0 disables it.
  double travel_penalty = 0.0;
  // Only actions whose cell is within this distance [cells] of the robot's
  // cell are feasible; <= 0 means every cell is reachable.
  double max_travel_cells = 0.0;
  // Cells the robot cannot reach (its base failed to get there): actions
  // standing in a cell whose entry is true are infeasible. Empty: none.
  std::vector<bool> excluded_cells;
  bool excludes(int cell) const {
    return cell >= 0 && static_cast<size_t>(cell) < excluded_cells.size() && excluded_cells[cell];
  }
  std::string validate() const;
};

// Draws one action uniformly among the feasible ones.
SensingAction randomAction(const ActionSet& actions, Rng& rng);
// Same, among the actions not standing in an excluded cell (throws
// std::runtime_error when none is left).
SensingAction randomAction(const ActionSet& actions, const PlanningParams& params, Rng& rng);

// Picks the best score, breaking exact ties uniformly at random; honours
// travel penalty and reachability. `rewards` is indexed like feasibleIds().
Decision selectAction(const ActionSet& actions, const std::vector<double>& rewards,
                      int current_cell, const PlanningParams& params, Rng& rng);

// How Sigma_z is formed for the one-step look-ahead observation
// z ~ N(X beta_tilde, Sigma_z).
//
// Default kDetectionOnly: the location terms describe where a real detection
// may have come from, given the observed y; before acting there is no y. Forming
// them from the sample (kSampleDetections) makes re-observing a suspected
// target look uninformative (its rows get large variance), and measured runs
// get stuck: on 16x16, k = 5, J = 1 the same four worlds took 37/1443/947/never
// (> 1500) measurements with kSampleDetections and 20/216/296/274 with
// kDetectionOnly (docs/model.md, "Look-ahead noise").
enum class LookaheadNoise {
  kDetectionOnly,     // diag(sigma^2(l)) only
  kSampleDetections,  // plus location terms where X beta_tilde >= c_thr, as UnIK
                      // would form them if the sample were the world
};
const char* toString(LookaheadNoise mode);
bool parseLookaheadNoise(const std::string& text, LookaheadNoise* out);

struct TsUnikParams {
  PlanningParams planning;
  LookaheadNoise lookahead = LookaheadNoise::kDetectionOnly;
  std::string validate() const;
};

// The exact expectation of eq. (8)'s ratio for one action: numerator
// -E||beta_tilde - beta_hat_t||^2, denominator E||beta_hat_t||^2, with
// beta_hat_t = beta_hat + K (z - X beta_hat), z ~ N(X beta_tilde, Sigma_z).
struct RewardTerms {
  double numerator = 0.0;
  double denominator = 0.0;
  double reward() const { return numerator / denominator; }
};

class TsUnikPlanner {
 public:
  TsUnikPlanner(const ActionSet& actions, const TsUnikParams& params);

  // Samples beta_tilde ~ N(beta_hat, P) and returns the best action for it.
  Decision decide(const UnikFilter& belief, int current_cell, Rng& rng) const;
  // Cells whose actions are no longer feasible (see PlanningParams::excluded_cells).
  void setExcludedCells(std::vector<bool> excluded) { params_.planning.excluded_cells = std::move(excluded); }
  // Reward terms of every feasible action (feasibleIds() order) for a sample.
  std::vector<RewardTerms> rewards(const UnikFilter& belief, const Eigen::VectorXd& sample) const;
  // beta_tilde ~ N(beta_hat, P), from the filter's square-root factor when it
  // keeps one, else from a Cholesky factorization of P (pivoted LDL^T when P
  // is only semi-definite).
  static Eigen::VectorXd samplePosterior(const UnikFilter& belief, Rng& rng);

  // The entries of P and P^2 any field of view needs; give it to
  // UnikFilter::maintainSquaredBand() so decisions skip forming P^2.
  const std::shared_ptr<const CovarianceBand>& band() const { return band_; }

  static constexpr int kSimdLanes = 8;  // actions per SIMD batch (one AVX-512 register of doubles)

 private:
  const ActionSet& actions_;
  TsUnikParams params_;
  std::shared_ptr<const CovarianceBand> band_;
  // Feasible actions (indexes into feasibleIds()) in groups of up to
  // kSimdLanes with one field-of-view size Q, scored together on SIMD lanes.
  // A group's band indexes of its FOV pairs (i, j), j <= i, in that order,
  // interleaved by lane: pair k of lane l at lane_pairs_[pairs_start + k *
  // kSimdLanes + l] (padding lanes repeat the last action).
  struct ActionGroup {
    int fov_size = 0;
    std::vector<int> actions;
    size_t pairs_start = 0;
  };
  std::vector<ActionGroup> groups_;
  std::vector<uint32_t> lane_pairs_;
  // Distinct row ranges [cells] and, per row of each feasible action, which.
  std::vector<double> range_values_;
  std::vector<size_t> row_start_;
  std::vector<uint16_t> row_range_id_;

  // What depends on the belief's UnikParams, built on first use and rebuilt
  // when they change (a planner serves one thread): sigma^2 of every row and,
  // per row, the location field it would open if the sample crossed c_thr
  // there (other rows of the field and their swap probabilities).
  struct SwapEntry {
    int row;
    double probability;
  };
  void prepareModel(const UnikParams& model) const;
  mutable bool model_ready_ = false;
  mutable UnikParams model_;
  mutable std::vector<double> row_variance_;
  mutable std::vector<size_t> field_start_;  // per row (row_start_ numbering), plus one
  mutable std::vector<SwapEntry> field_entries_;
};

struct NatsTsParams {
  PlanningParams planning;
  double signal = 1.0;  // mu: value of a target in the binarized sample
};

// NATS-TS: the sample is the posterior draw clipped at 0 and thresholded at
// max/2; each action's loss is the L1 distance of the noiseless look-ahead
// posterior mean to it plus 0.01 when their supports differ.
class NatsTsPlanner {
 public:
  NatsTsPlanner(const ActionSet& actions, const NatsTsParams& params);
  Decision decide(const NatsEstimator& belief, int current_cell, Rng& rng) const;
  void setExcludedCells(std::vector<bool> excluded) { params_.planning.excluded_cells = std::move(excluded); }
  Eigen::VectorXd sample(const NatsEstimator& belief, Rng& rng) const;
  // Loss of every feasible action for a binarized sample.
  std::vector<double> losses(const NatsEstimator& belief, const Eigen::VectorXd& sample) const;

 private:
  const ActionSet& actions_;
  NatsTsParams params_;
};

}  // namespace unik
