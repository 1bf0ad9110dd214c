#include "unik_search/core/occupancy_planner.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace unik {

namespace {

// log of the logistic function, stable for any x.
double logLogistic(double x) { return x > 0.0 ? -std::log1p(std::exp(-x)) : x - std::log1p(std::exp(x)); }

// Half-normal quadrature: |z|, z ~ N(0, 1), by the midpoint rule on [0, 8]
// (weights normalized; error < 1e-6 for the smooth integrands here).
constexpr int kNodes = 96;
struct Quadrature {
  double node[kNodes];
  double weight[kNodes];
  Quadrature() {
    const double h = 8.0 / kNodes;
    double total = 0.0;
    for (int i = 0; i < kNodes; ++i) {
      node[i] = (i + 0.5) * h;
      weight[i] = std::exp(-0.5 * node[i] * node[i]);
      total += weight[i];
    }
    for (double& w : weight) w /= total;
  }
};
const Quadrature& quadrature() {
  static const Quadrature q;
  return q;
}

}  // namespace

std::string OccupancyTsParams::validate() const {
  if (!(log_odds_step > 0.0 && log_odds_step <= 5.0)) return "occupancy planner log-odds step must be in (0, 5]";
  return planning.validate();
}

double OccupancyThompsonPlanner::ownCellProbability(int dx, int dy, double radial_sigma_cells) {
  for (const Landing& l : radialLanding(dx, dy, radial_sigma_cells)) {
    if (l.dx == dx && l.dy == dy) return l.probability;
  }
  return 0.0;
}

double OccupancyThompsonPlanner::rowGainQuadrature(double log_odds, bool target, double range_cells,
                                                   double rho, const OccupancyParams& model) {
  const Quadrature& q = quadrature();
  const double sigma_target = std::sqrt(model.target_detection.variance(range_cells));
  const double sigma_empty = std::sqrt(model.empty_detection.variance(range_cells));
  const double sign = target ? 1.0 : -1.0;
  const double before = logLogistic(sign * log_odds);
  const double log_rho = std::log(rho);
  const double log_not_rho = std::log1p(-rho);
  // Evidence the filter's own-cell mixture draws from a reading y.
  auto evidence = [&](double y) {
    const double a = rowLogLikelihoodRatio(y, range_cells, model);
    if (rho >= 1.0) return a;
    if (rho <= 0.0) return 0.0;
    return logAddExp(log_not_rho, log_rho + a);
  };
  auto expectedGain = [&](bool perceived_target, double sigma) {
    double sum = 0.0;
    for (int i = 0; i < kNodes; ++i) {
      const double magnitude = sigma * q.node[i];
      const double y = std::clamp(perceived_target ? 1.0 - magnitude : magnitude, 0.0, 1.0);
      sum += q.weight[i] * logLogistic(sign * (log_odds + evidence(y)));
    }
    return sum - before;
  };
  if (!target) return expectedGain(false, sigma_empty);
  double gain = 0.0;
  if (rho > 0.0) gain += rho * expectedGain(true, sigma_target);
  if (rho < 1.0) gain += (1.0 - rho) * expectedGain(false, sigma_empty);
  return gain;
}

OccupancyThompsonPlanner::OccupancyThompsonPlanner(const ActionSet& actions, const OccupancyParams& model,
                                                   const OccupancyTsParams& params)
    : actions_(actions), model_(model), params_(params) {
  for (const std::string& e : {model.validate(), params.validate()}) {
    if (!e.empty()) throw std::invalid_argument(e);
  }
  const FovParams& fov = actions.fovParams();
  reach_ = static_cast<int>(std::ceil(fov.max_range_cells));
  // Classes of offsets: (min, max) of |dx|, |dy| fixes the range and, by
  // symmetry, rho.
  const int side = reach_ + 1;
  class_of_.assign(static_cast<size_t>(side) * side, -1);
  std::vector<std::pair<int, int>> class_offsets;
  for (int a = 0; a <= reach_; ++a) {
    for (int b = a; b <= reach_; ++b) {
      if (a == 0 && b == 0) continue;
      class_of_[a * side + b] = static_cast<int>(class_offsets.size());
      class_offsets.push_back({a, b});
    }
  }
  classes_ = static_cast<int>(class_offsets.size());
  bins_ = 2 * static_cast<int>(std::ceil(OccupancyFilter::kMaxLogOdds / params.log_odds_step)) + 1;
  table_.assign(static_cast<size_t>(2) * bins_ * classes_, 0.0);
  for (int k = 0; k < classes_; ++k) {
    const auto [a, b] = class_offsets[k];
    const double range = std::hypot(double(a), double(b));
    if (range > fov.max_range_cells + 1e-9) continue;  // never in a field of view
    const double rho = ownCellProbability(a, b, model.location.radial_sigma_cells);
    for (int t = 0; t < 2; ++t) {
      for (int bin = 0; bin < bins_; ++bin) {
        const double log_odds = (bin - (bins_ - 1) / 2) * params.log_odds_step;
        table_[(static_cast<size_t>(t) * bins_ + bin) * classes_ + k] =
            rowGainQuadrature(log_odds, t == 1, range, rho, model);
      }
    }
  }
  // Unclipped fields of view, from a grid just large enough around the robot.
  const GridGeometry& grid = actions.grid();
  const GridGeometry local{2 * reach_ + 1, 2 * reach_ + 1, grid.cell_size_m};
  const int centre = local.index(reach_, reach_);
  for (int h = 0; h < kHeadingCount; ++h) {
    for (const FovCell& row : fieldOfView(local, {centre, static_cast<Heading>(h)}, fov)) {
      const CellCoord c = local.coord(row.cell);
      const int dx = c.x - reach_;
      const int dy = c.y - reach_;
      templates_[h].push_back({dy * grid.width + dx, offsetClass(dx, dy)});
    }
  }
}

int OccupancyThompsonPlanner::offsetClass(int dx, int dy) const {
  const int a = std::min(std::abs(dx), std::abs(dy));
  const int b = std::max(std::abs(dx), std::abs(dy));
  if (b > reach_) return -1;
  return class_of_[a * (reach_ + 1) + b];
}

int OccupancyThompsonPlanner::logOddsBin(double log_odds) const {
  const int half = (bins_ - 1) / 2;
  const int bin = static_cast<int>(std::lround(log_odds / params_.log_odds_step)) + half;
  return std::clamp(bin, 0, bins_ - 1);
}

double OccupancyThompsonPlanner::rowGain(double log_odds, bool target, int dx, int dy) const {
  const int k = offsetClass(dx, dy);
  if (k < 0) return 0.0;
  return table_[(static_cast<size_t>(target ? 1 : 0) * bins_ + logOddsBin(log_odds)) * classes_ + k];
}

std::vector<unsigned char> OccupancyThompsonPlanner::sampleWorld(const OccupancyFilter& belief, Rng& rng) {
  const Eigen::VectorXd& log_odds = belief.logOdds();
  std::vector<unsigned char> world(log_odds.size());
  for (Eigen::Index i = 0; i < log_odds.size(); ++i) {
    world[i] = rng.uniform() < 1.0 / (1.0 + std::exp(-log_odds[i])) ? 1 : 0;
  }
  return world;
}

std::vector<double> OccupancyThompsonPlanner::gains(const OccupancyFilter& belief,
                                                    const std::vector<unsigned char>& world) const {
  const GridGeometry& grid = actions_.grid();
  const Eigen::VectorXd& log_odds = belief.logOdds();
  const int m = grid.cellCount();
  if (log_odds.size() != m || static_cast<int>(world.size()) != m) {
    throw std::invalid_argument("occupancy planner: belief or world does not match the grid");
  }
  // Per cell, where its row gains start in the table: O(M).
  std::vector<int> base(m);
  for (int i = 0; i < m; ++i) base[i] = ((world[i] ? bins_ : 0) + logOddsBin(log_odds[i])) * classes_;
  const std::vector<int>& ids = actions_.feasibleIds();
  std::vector<double> out(ids.size(), 0.0);
  const double* table = table_.data();
  for (size_t i = 0; i < ids.size(); ++i) {
    const SensingAction action = SensingAction::fromId(ids[i]);
    const std::vector<FovCell>& fov = actions_.fov(ids[i]);
    const std::vector<TemplateRow>& rows = templates_[static_cast<int>(action.heading)];
    double sum = 0.0;
    if (fov.size() == rows.size()) {  // unclipped: the template, no index arithmetic
      for (const TemplateRow& r : rows) sum += table[base[action.cell + r.index_offset] + r.offset_class];
    } else {
      const CellCoord origin = grid.coord(action.cell);
      for (const FovCell& row : fov) {
        const CellCoord c = grid.coord(row.cell);
        const int k = offsetClass(c.x - origin.x, c.y - origin.y);
        if (k >= 0) sum += table[base[row.cell] + k];
      }
    }
    out[i] = sum;
  }
  return out;
}

Decision OccupancyThompsonPlanner::decide(const OccupancyFilter& belief, int current_cell, Rng& rng) const {
  const std::vector<unsigned char> world = sampleWorld(belief, rng);
  return selectAction(actions_, gains(belief, world), current_cell, params_.planning, rng);
}

}  // namespace unik
