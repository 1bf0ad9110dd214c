#include "unik_search/core/unik.hpp"

#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "unik_search/core/operator_observation.hpp"

namespace unik {

const char* toString(SwapWeighting weighting) {
  return weighting == SwapWeighting::kUniform ? "uniform" : "radial_gaussian";
}

bool parseSwapWeighting(const std::string& text, SwapWeighting* out) {
  if (text == "uniform") {
    *out = SwapWeighting::kUniform;
  } else if (text == "radial_gaussian") {
    *out = SwapWeighting::kRadialGaussian;
  } else {
    return false;
  }
  return true;
}

std::string UnikParams::validate() const {
  auto positive = [](double v) { return v > 0.0 && std::isfinite(v); };
  auto nonneg = [](double v) { return v >= 0.0 && std::isfinite(v); };
  if (!positive(prior_variance)) return "prior_variance must be > 0";
  if (!nonneg(regularization)) return "regularization must be >= 0";
  if (!(detection_threshold > 0.0 && detection_threshold <= 1.0)) {
    return "detection_threshold must be in (0, 1]";
  }
  if (!nonneg(field_radial_cells)) return "field_radial_cells must be >= 0";
  if (!(field_angular_deg >= 0.0 && field_angular_deg <= 180.0)) {
    return "field_angular_deg must be in [0, 180]";
  }
  if (!nonneg(swap_radial_sigma_cells)) return "swap_radial_sigma_cells must be >= 0";
  if (!positive(constant_variance)) return "constant_variance must be > 0";
  return detection.validate();
}

UnikParams luParams(UnikParams unik_params) {
  unik_params.binarize_observations = true;
  unik_params.range_dependent_variance = false;
  unik_params.model_location = true;
  return unik_params;
}

std::vector<FovCell> rowGeometry(const GridGeometry& grid, const Measurement& m) {
  std::vector<FovCell> rows(m.cells.size());
  const CellCoord origin = grid.coord(m.action.cell);
  const Eigen::Vector2d dir = headingDirection(m.action.heading);
  for (size_t q = 0; q < m.cells.size(); ++q) {
    const CellCoord c = grid.coord(m.cells[q]);
    const double dx = c.x - origin.x;
    const double dy = c.y - origin.y;
    rows[q].cell = m.cells[q];
    rows[q].range_cells = m.ranges[q];
    rows[q].bearing_rad = std::atan2(dir.x() * dy - dir.y() * dx, dir.x() * dx + dir.y() * dy);
  }
  return rows;
}

namespace {

// S^-1 of a symmetric positive definite S by Gauss-Jordan sweeps (Goodnight's
// sweep operator): Q rank-1 updates, faster than Cholesky solves with a
// matrix right-hand side at these sizes. Throws when a pivot is not positive.
Eigen::MatrixXd inverseSpd(Eigen::MatrixXd a) {
  const int n = static_cast<int>(a.rows());
  Eigen::VectorXd col(n);
  for (int k = 0; k < n; ++k) {
    if (!(a(k, k) > 0.0)) throw std::runtime_error("UnIK: innovation covariance is not positive definite");
    col = a.col(k);
    const double inv = 1.0 / col[k];
    a.noalias() -= (col * inv) * col.transpose();
    a.col(k) = col * inv;
    a.row(k) = col.transpose() * inv;
    a(k, k) = -inv;
  }
  return -a;
}

// Wraps an angle difference of two bearings in [-pi, pi] back into [-pi, pi].
double wrapAngle(double a) {
  if (a > M_PI) return a - 2.0 * M_PI;
  if (a < -M_PI) return a + 2.0 * M_PI;
  return a;
}
}  // namespace

std::vector<LocationField> locationFields(const std::vector<FovCell>& rows,
                                          const std::vector<double>& y, const UnikParams& params) {
  constexpr double kEps = 1e-9;
  const double angular = params.field_angular_deg * M_PI / 180.0;
  std::vector<LocationField> fields;
  for (size_t o = 0; o < rows.size(); ++o) {
    if (!(y[o] >= params.detection_threshold)) continue;
    LocationField field;
    field.observed_row = static_cast<int>(o);
    for (size_t q = 0; q < rows.size(); ++q) {
      const double radial = rows[q].range_cells - rows[o].range_cells;
      if (std::abs(radial) > params.field_radial_cells + kEps) continue;
      if (std::abs(wrapAngle(rows[q].bearing_rad - rows[o].bearing_rad)) > angular + kEps) continue;
      field.rows.push_back(static_cast<int>(q));
      double weight = 1.0;
      if (params.swap_weighting == SwapWeighting::kRadialGaussian) {
        const double s = params.swap_radial_sigma_cells;
        weight = s > 0.0 ? std::exp(-0.5 * radial * radial / (s * s)) : (q == o ? 1.0 : 0.0);
      }
      field.probability.push_back(weight);
    }
    double total = 0.0;
    for (double w : field.probability) total += w;
    for (double& w : field.probability) w /= total;
    fields.push_back(std::move(field));
  }
  return fields;
}

// One variance per row, chosen before the row's label is known: the targets'
// sigma^2(l) (methodParamsForSensor puts it in params.detection) even where the
// ground truth gives empty cells their own, smaller one, so that a miss is not
// taken for precise evidence of an empty cell (docs/sensor_model.md).
double detectionVariance(const FovCell& row, const UnikParams& params) {
  return params.range_dependent_variance ? params.detection.variance(row.range_cells)
                                         : params.constant_variance;
}

bool addLocationTerms(const std::vector<FovCell>& rows, const std::vector<double>& y,
                      const UnikParams& params, Eigen::Ref<Eigen::MatrixXd> sigma) {
  if (!params.model_location) return false;
  bool added = false;
  // Table I: if the target seen at o is truly at q != o, the location noise
  // vector is +1 at o and -1 at q. Accumulate E[n n^T] over q.
  for (const LocationField& field : locationFields(rows, y, params)) {
    const int o = field.observed_row;
    for (size_t i = 0; i < field.rows.size(); ++i) {
      const int q = field.rows[i];
      if (q == o) continue;
      const double p = field.probability[i];
      sigma(o, o) += p;
      sigma(q, q) += p;
      sigma(o, q) -= p;
      sigma(q, o) -= p;
      added = true;
    }
  }
  return added;
}

Eigen::MatrixXd noiseCovariance(const std::vector<FovCell>& rows, const std::vector<double>& y,
                                const UnikParams& params) {
  if (y.size() != rows.size()) {
    throw std::invalid_argument("UnIK: " + std::to_string(y.size()) + " observations for " +
                                std::to_string(rows.size()) + " field-of-view rows");
  }
  const int q_count = static_cast<int>(rows.size());
  Eigen::MatrixXd sigma = Eigen::MatrixXd::Zero(q_count, q_count);
  for (int q = 0; q < q_count; ++q) sigma(q, q) = detectionVariance(rows[q], params);
  addLocationTerms(rows, y, params, sigma);
  return sigma;
}

UnikFilter::UnikFilter(const GridGeometry& grid, const UnikParams& params, std::string name)
    : grid_(grid), params_(params), name_(std::move(name)) {
  const std::string error = params.validate();
  if (!error.empty()) throw std::invalid_argument("UnIK parameters: " + error);
  const int m = grid.cellCount();
  mean_ = Eigen::VectorXd::Constant(m, 1.0 / m);
  covariance_ = Eigen::MatrixXd::Identity(m, m) * params.prior_variance;
  if (params.keep_square_root) {
    square_root_ = Eigen::MatrixXd::Identity(m, m) * std::sqrt(params.prior_variance);
  }
}

std::unique_ptr<Estimator> UnikFilter::clone() const { return std::make_unique<UnikFilter>(*this); }

const Eigen::MatrixXd& UnikFilter::covariance() const {
  if (upper_stale_) {
    // Mirror in cache-sized tiles: a whole-matrix transposed copy strides
    // through memory and costs several times more on large grids.
    constexpr int kTile = 64;
    const int m = static_cast<int>(covariance_.rows());
    for (int j = 0; j < m; j += kTile) {
      const int width = std::min(kTile, m - j);
      auto diagonal = covariance_.block(j, j, width, width);
      diagonal.triangularView<Eigen::StrictlyUpper>() = diagonal.transpose();
      for (int i = j + kTile; i < m; i += kTile) {
        const int height = std::min(kTile, m - i);
        covariance_.block(j, i, width, height) = covariance_.block(i, j, height, width).transpose();
      }
    }
    upper_stale_ = false;
  }
  return covariance_;
}

void UnikFilter::maintainSquaredBand(std::shared_ptr<const CovarianceBand> band) {
  if (band && band->grid().cellCount() != grid_.cellCount()) {
    throw std::invalid_argument("UnIK: covariance band of another grid");
  }
  band_ = std::move(band);
  squared_band_.clear();
  if (band_) band_->square(covariance(), &squared_band_);
}

const std::vector<double>* UnikFilter::squaredBand(const CovarianceBand& layout) const {
  return band_ && band_->sameLayout(layout) ? &squared_band_ : nullptr;
}

void UnikFilter::integrate(const Measurement& measurement) {
  if (isOperatorObservation(measurement)) {
    // beta_cell observed as 1 or 0 with variance (1 - c)^2: no location
    // field, no binarization (operator_observation.hpp).
    update(measurement.cells, Eigen::VectorXd::Constant(1, operatorRowValue(measurement)),
           Eigen::MatrixXd::Constant(1, 1, operatorRowVariance(measurement)));
    ++integrated_;
    return;
  }
  if (hasOcclusion(measurement)) {
    integrateOccluded(measurement);
    ++integrated_;
    return;
  }
  const std::vector<FovCell> rows = rowGeometry(grid_, measurement);
  const std::vector<double> y = observations(measurement.y);
  const Eigen::MatrixXd sigma_z = noiseCovariance(rows, y, params_);
  update(measurement.cells, Eigen::Map<const Eigen::VectorXd>(y.data(), static_cast<int>(y.size())),
         sigma_z);
  ++integrated_;
}

std::vector<double> UnikFilter::observations(std::vector<double> y) const {
  if (params_.binarize_observations) {
    for (double& v : y) v = v >= params_.detection_threshold ? 1.0 : 0.0;
  }
  return y;
}

void UnikFilter::integrateOccluded(const Measurement& measurement) {
  // The seen rows only (v > 0): a hidden row says nothing, and a target seen
  // elsewhere cannot truly be in a hidden cell, so no location field reaches it.
  Measurement seen;
  seen.action = measurement.action;
  std::vector<double> visibility;
  for (size_t q = 0; q < measurement.cells.size(); ++q) {
    const double v = rowVisibility(measurement, q);
    if (!(v > 0.0)) continue;
    seen.cells.push_back(measurement.cells[q]);
    seen.y.push_back(measurement.y[q]);
    seen.ranges.push_back(measurement.ranges[q]);
    visibility.push_back(v);
  }
  if (seen.cells.empty()) return;
  const std::vector<FovCell> rows = rowGeometry(grid_, seen);
  const std::vector<double> y = observations(seen.y);
  // A row seen v of its cell reads as its target's with probability v, as
  // an empty cell's otherwise: y = v beta + n, Var n = sigma^2 + v (1 - v)
  // (the mixture's two moments at beta = 1; at beta = 0 the variance is
  // inflated by v (1 - v)). With the one-hot rows the filter keeps, that is
  // y / v = beta + n / v: Sigma_z -> V^-1 (Sigma_z + diag(v (1 - v))) V^-1
  // (docs/sensor_model.md, "Visibility").
  Eigen::MatrixXd sigma_z = noiseCovariance(rows, y, params_);
  const int q_count = static_cast<int>(y.size());
  Eigen::VectorXd scaled_y(q_count);
  Eigen::VectorXd inverse(q_count);
  for (int q = 0; q < q_count; ++q) {
    const double v = visibility[static_cast<size_t>(q)];
    sigma_z(q, q) += v * (1.0 - v);
    inverse[q] = 1.0 / v;
    scaled_y[q] = y[static_cast<size_t>(q)] / v;
  }
  sigma_z = (inverse.asDiagonal() * sigma_z * inverse.asDiagonal()).eval();
  update(seen.cells, scaled_y, sigma_z);
}

void UnikFilter::update(const std::vector<int>& cells, const Eigen::VectorXd& y,
                        const Eigen::MatrixXd& sigma_z) {
  const int m = grid_.cellCount();
  const int q_count = static_cast<int>(cells.size());
  Eigen::MatrixXd& p = covariance_;
  // P X^T: the FOV columns of P, read from the lower triangle (column c is
  // row c left of the diagonal, then column c from the diagonal down).
  Eigen::MatrixXd p_x(m, q_count);
  for (int q = 0; q < q_count; ++q) {
    const int c = cells[q];
    p_x.col(q).head(c) = p.row(c).head(c).transpose();
    p_x.col(q).tail(m - c) = p.col(c).tail(m - c);
  }
  Eigen::MatrixXd p_ff(q_count, q_count);
  for (int q = 0; q < q_count; ++q) p_ff.row(q) = p_x.row(cells[q]);
  // A = X P X^T + Sigma_z; S = A + lambda I (eq. 4); K = P X^T S^-1 (Q x Q
  // core S^-1 kept separate: every product with P X^T is one M x Q x Q GEMM).
  const Eigen::MatrixXd a = p_ff + sigma_z;
  Eigen::VectorXd residual(q_count);
  for (int q = 0; q < q_count; ++q) residual[q] = y[q] - mean_[cells[q]];

  // Joseph form (eq. 6), P_new = (I - K X) P (I - K X)^T + K Sigma_z K^T. With
  // K = P X^T Kq it expands, for any core Kq, to
  //   P_new = P + P X^T H (P X^T)^T,  H = Kq A Kq^T - Kq - Kq^T,
  // a symmetric rank-Q update (H = -S^-1 (S + lambda I) S^-1 when Kq = S^-1).
  // -H is positive definite; P -= W W^T with W = P X^T chol(-H) writes only
  // the lower triangle.
  Eigen::MatrixXd h;
  Eigen::MatrixXd w;
  bool factored = false;
  if (params_.regularization == 0.0) {
    // S = A = L L^T: -H = S^-1 = L^-T L^-1, so W = P X^T L^-T and
    // K (y - X beta_hat) = W L^-1 (y - X beta_hat): no S^-1, no H.
    const Eigen::LLT<Eigen::MatrixXd> s_chol(a);
    if (s_chol.info() == Eigen::Success) {
      // L^-1 is Q x Q; one GEMM with it beats a triangular solve with M
      // right-hand sides at these sizes.
      const Eigen::MatrixXd l_inv = s_chol.matrixL().solve(Eigen::MatrixXd::Identity(q_count, q_count));
      w.noalias() = p_x * l_inv.transpose();
      mean_.noalias() += w * (l_inv * residual);  // eq. (5)
      if (params_.keep_square_root) h = -(l_inv.transpose() * l_inv);  // the square-root update needs H
      factored = true;
    }
  }
  if (!factored) {
    Eigen::MatrixXd innovation_cov = a;
    innovation_cov.diagonal().array() += params_.regularization;
    const Eigen::MatrixXd gain_core = inverseSpd(innovation_cov);  // S^-1
    mean_.noalias() += p_x * (gain_core * residual);  // eq. (5): K (y - X beta_hat)
    h = gain_core * a * gain_core.transpose() - gain_core - gain_core.transpose();
    h = 0.5 * (h + h.transpose());
    const Eigen::LLT<Eigen::MatrixXd> neg_h(-h);
    if (neg_h.info() == Eigen::Success) {
      w = p_x * neg_h.matrixL().toDenseMatrix();
      factored = true;
    }
  }
  if (factored) {
    if (band_) {
      // (P - W W^T)^2 = P^2 - (P W) W^T - W (P W)^T + W (W^T W) W^T.
      const Eigen::MatrixXd p_w = p.selfadjointView<Eigen::Lower>() * w;
      const Eigen::MatrixXd w_gram = w * (w.transpose() * w);
      band_->addProducts(-p_w, w, w_gram, w, &squared_band_);
    }
    p.selfadjointView<Eigen::Lower>().rankUpdate(w, -1.0);
  } else {
    // Rounding made H indefinite: split it into its positive and negative parts.
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(h);
    const Eigen::VectorXd values = eig.eigenvalues();
    const Eigen::MatrixXd basis = p_x * eig.eigenvectors();
    const Eigen::MatrixXd pos = basis * values.cwiseMax(0.0).cwiseSqrt().asDiagonal();
    const Eigen::MatrixXd neg = basis * (-values).cwiseMax(0.0).cwiseSqrt().asDiagonal();
    p.selfadjointView<Eigen::Lower>().rankUpdate(pos, 1.0);
    p.selfadjointView<Eigen::Lower>().rankUpdate(neg, -1.0);
    upper_stale_ = true;
    if (band_) band_->square(covariance(), &squared_band_);  // rare: form it anew
  }
  upper_stale_ = true;

  if (params_.keep_square_root) {
    // P_new = A (I - V C V^T) A^T with V = (X A)^T and C = -H. Pick B = I -
    // V D V^T with B B^T = I - V C V^T: with G = V^T V, D = G^-1/2 E G^-1/2
    // and E = I - (I - G^1/2 C G^1/2)^1/2. Then A_new = A B.
    Eigen::MatrixXd v(m, q_count);
    for (int q = 0; q < q_count; ++q) v.col(q) = square_root_.row(cells[q]).transpose();
    const Eigen::MatrixXd g = v.transpose() * v;
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> g_eig(g);
    const Eigen::VectorXd g_vals = g_eig.eigenvalues().cwiseMax(0.0);
    Eigen::VectorXd g_inv_half_vals(q_count);
    for (int i = 0; i < q_count; ++i) {
      g_inv_half_vals[i] = g_vals[i] > 1e-300 ? 1.0 / std::sqrt(g_vals[i]) : 0.0;
    }
    const Eigen::MatrixXd& g_vecs = g_eig.eigenvectors();
    const Eigen::MatrixXd g_half = g_vecs * g_vals.cwiseSqrt().asDiagonal() * g_vecs.transpose();
    const Eigen::MatrixXd g_inv_half = g_vecs * g_inv_half_vals.asDiagonal() * g_vecs.transpose();
    Eigen::MatrixXd inner = g_half * (-h) * g_half;
    inner = Eigen::MatrixXd::Identity(q_count, q_count) - 0.5 * (inner + inner.transpose());
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> inner_eig(inner);
    const Eigen::VectorXd root = inner_eig.eigenvalues().cwiseMax(0.0).cwiseSqrt();
    const Eigen::MatrixXd e = Eigen::MatrixXd::Identity(q_count, q_count) -
                              inner_eig.eigenvectors() * root.asDiagonal() * inner_eig.eigenvectors().transpose();
    const Eigen::MatrixXd d = g_inv_half * e * g_inv_half;
    const Eigen::MatrixXd a_v = square_root_ * v;
    square_root_.noalias() -= a_v * (d * v.transpose());
  }
}

double UnikFilter::probabilityDone() const {
  return gaussianProbabilityDone(mean(), varianceDiagonal(), support());
}

}  // namespace unik
