#pragma once
// UnIK: Kalman-filter inference with detection and location uncertainty
// (paper Section IV-A, Algorithm 1). LU (location uncertainty only) is the
// same filter with binarized observations and a constant detection variance.
#include <string>
#include <vector>

#include <Eigen/Core>

#include <memory>

#include "unik_search/core/action.hpp"
#include "unik_search/core/covariance_band.hpp"
#include "unik_search/core/estimator.hpp"
#include "unik_search/core/noise.hpp"

namespace unik {

// How the probability of each possible true cell in a location-uncertainty
// field is chosen (Table I swaps).
enum class SwapWeighting {
  kUniform,         // 1/|field| per cell, the paper's worked example
  kRadialGaussian,  // proportional to N(range_q - range_observed; 0, r_u^2)
};
const char* toString(SwapWeighting weighting);
bool parseSwapWeighting(const std::string& text, SwapWeighting* out);

struct UnikParams {
  double prior_variance = 1.0;       // sigma_0^2, P_0 = sigma_0^2 I
  // lambda_t, added to the innovation covariance. 0 by default: Sigma_z >=
  // sigma^2(1) I already conditions S, and with lambda = 0 the posterior does
  // not depend on the order measurements arrive in (1e-15 vs 5e-5 apart
  // after 250 measurements with lambda = 1e-6), which decentralized agents need.
  double regularization = 0.0;
  double detection_threshold = 0.5;  // c_thr: y >= c_thr marks a possible target
  double field_radial_cells = 1.0;   // [cells] field extent along the line of sight, +-r_u
  double field_angular_deg = 15.0;   // [deg] field extent across it, +-theta_u
  SwapWeighting swap_weighting = SwapWeighting::kRadialGaussian;
  double swap_radial_sigma_cells = 1.0;  // [cells] r_u used by kRadialGaussian
  bool model_location = true;            // false: detection variance only (plain KF)
  bool binarize_observations = false;    // LU: replace y by 1(y >= c_thr)
  bool range_dependent_variance = true;  // false (LU): constant_variance on every row
  double constant_variance = 0.005;      // used when !range_dependent_variance
  DetectionNoiseModel detection;         // the filter's model of sigma^2(l)
  // Keep a square-root factor A (P = A A^T) alongside P so that posterior
  // samples cost O(M^2) instead of an O(M^3) factorization; worth it on large
  // grids. Costs two more O(M^2 Q) products per update.
  bool keep_square_root = false;
  std::string validate() const;
};

// A possible target seen at `observed_row` and the rows of the measurement
// where it may truly be, with the probability of each.
struct LocationField {
  int observed_row = 0;
  std::vector<int> rows;
  std::vector<double> probability;  // sums to 1; includes observed_row
};

// Geometry of a measurement's rows as seen from its action's pose.
std::vector<FovCell> rowGeometry(const GridGeometry& grid, const Measurement& m);

// Location-uncertainty fields of every row with y >= c_thr: rows within
// +-field_radial of the observed row's range and within +-field_angular of its
// bearing (the line of sight), all inside the measurement's field of view.
std::vector<LocationField> locationFields(const std::vector<FovCell>& rows,
                                          const std::vector<double>& y, const UnikParams& params);

// Sigma_z for a measurement: diag(sigma^2(l_q)) plus, per location field, the
// second moments E[n n^T] of the Table I swap vectors (+1 at the observed row,
// -1 at the true row). Symmetric positive definite.
Eigen::MatrixXd noiseCovariance(const std::vector<FovCell>& rows, const std::vector<double>& y,
                                const UnikParams& params);
// The pieces of noiseCovariance(): a row's detection variance sigma^2(l)
// (or the constant LU variance), and the location terms added in place to a
// Q x Q matrix (returns whether any was added).
double detectionVariance(const FovCell& row, const UnikParams& params);
bool addLocationTerms(const std::vector<FovCell>& rows, const std::vector<double>& y,
                      const UnikParams& params, Eigen::Ref<Eigen::MatrixXd> sigma);

class UnikFilter : public Estimator {
 public:
  UnikFilter(const GridGeometry& grid, const UnikParams& params, std::string name = "unik");

  void integrate(const Measurement& measurement) override;
  Eigen::VectorXd mean() const override { return mean_; }
  Eigen::VectorXd varianceDiagonal() const override { return covariance_.diagonal(); }
  // gaussianProbabilityDone of the posterior's marginals (not calibrated).
  double probabilityDone() const override;
  std::string name() const override { return name_; }
  std::unique_ptr<Estimator> clone() const override;

  const Eigen::VectorXd& meanRef() const { return mean_; }
  // Full symmetric P. Updates write the lower triangle only; the upper one is
  // mirrored here on demand (once per change).
  const Eigen::MatrixXd& covariance() const;
  // P's storage: only the lower triangle is current (no mirroring).
  const Eigen::MatrixXd& covarianceLower() const { return covariance_; }
  // A with P = A A^T, when params.keep_square_root (else empty).
  const Eigen::MatrixXd& squareRoot() const { return square_root_; }
  const UnikParams& params() const { return params_; }
  const GridGeometry& grid() const { return grid_; }

  // Keep the band of P^2 current at every update (an extra O(M^2 Q)
  // symmetric product per update) so TS-UnIK decisions skip forming it: worth
  // it on large grids, where forming it dominates a decision.
  void maintainSquaredBand(std::shared_ptr<const CovarianceBand> band);
  // The maintained band of P^2 if it has this layout, else nullptr.
  const std::vector<double>* squaredBand(const CovarianceBand& layout) const;

  // One Kalman update with explicit rows, observations and Sigma_z (used by
  // integrate() and by tests that check the closed form).
  void update(const std::vector<int>& cells, const Eigen::VectorXd& y, const Eigen::MatrixXd& sigma_z);

 private:
  // integrate() for a measurement with some row not fully seen: hidden rows
  // (v = 0) left out, each seen row moment-matched to its visibility mixture.
  void integrateOccluded(const Measurement& measurement);
  // The readings the update uses: y, or LU's 1(y >= c_thr).
  std::vector<double> observations(std::vector<double> y) const;
  GridGeometry grid_;
  UnikParams params_;
  std::string name_;
  Eigen::VectorXd mean_;
  mutable Eigen::MatrixXd covariance_;
  mutable bool upper_stale_ = false;
  Eigen::MatrixXd square_root_;
  std::shared_ptr<const CovarianceBand> band_;
  std::vector<double> squared_band_;
};

// The LU baseline's parameters derived from UnIK's.
UnikParams luParams(UnikParams unik_params);

}  // namespace unik
