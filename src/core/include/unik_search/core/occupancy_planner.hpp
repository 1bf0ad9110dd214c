#pragma once
// Thompson sampling for the occupancy filter: draw a world from the per-cell
// posterior (independent Bernoulli cells) and pick the action whose
// measurement is expected to raise the log-probability the filter gives the
// drawn world's labels the most (the expected reduction of its log loss),
// with the common travel penalty. O(M + N Q) per decision, no M x M matrix.
#include <string>
#include <vector>

#include "unik_search/core/occupancy.hpp"
#include "unik_search/core/planner.hpp"

namespace unik {

struct OccupancyTsParams {
  PlanningParams planning;
  // [nats] log-odds resolution of the precomputed gain table.
  double log_odds_step = 0.2;
  std::string validate() const;
};

class OccupancyThompsonPlanner {
 public:
  // `model` is the filter's sensor model (sigma^2(l) for targets and empty
  // cells, r_u); the gain table is built from it once.
  OccupancyThompsonPlanner(const ActionSet& actions, const OccupancyParams& model,
                           const OccupancyTsParams& params);

  Decision decide(const OccupancyFilter& belief, int current_cell, Rng& rng) const;
  // One world: cell i holds a target with probability p_i, independently.
  static std::vector<unsigned char> sampleWorld(const OccupancyFilter& belief, Rng& rng);
  // Expected gain of every feasible action (feasibleIds() order) for a world.
  std::vector<double> gains(const OccupancyFilter& belief, const std::vector<unsigned char>& world) const;

  // The per-row look-ahead model. A row at offset (dx, dy) over a cell with
  // log-odds `log_odds` whose drawn label is `target`: a target is perceived
  // in its own cell with probability rho (the own-cell mass of radialLanding),
  // else the row reads background; the filter's evidence is then
  // log((1 - rho) + rho lambda(y)). Returns E_y[log P_new(label) - log P_old(label)]
  // [nats], from the table (log-odds rounded to the table step).
  double rowGain(double log_odds, bool target, int dx, int dy) const;
  // The same expectation by quadrature at exact log-odds (builds the table).
  static double rowGainQuadrature(double log_odds, bool target, double range_cells,
                                  double own_cell_probability, const OccupancyParams& model);
  // rho for offset (dx, dy): own-cell mass along the line of sight.
  static double ownCellProbability(int dx, int dy, double radial_sigma_cells);

  // Cells whose actions are no longer feasible (see PlanningParams::excluded_cells).
  void setExcludedCells(std::vector<bool> excluded) { params_.planning.excluded_cells = std::move(excluded); }

 private:
  int offsetClass(int dx, int dy) const;  // -1 beyond the table's reach
  int logOddsBin(double log_odds) const;

  const ActionSet& actions_;
  OccupancyParams model_;
  OccupancyTsParams params_;
  int reach_ = 0;                  // [cells] largest |dx|, |dy| of a FOV row
  std::vector<int> class_of_;      // (min(|dx|,|dy|), max(|dx|,|dy|)) -> class
  int classes_ = 0;
  int bins_ = 0;
  std::vector<double> table_;      // [(target * bins + bin) * classes + class]
  // Unclipped field of view per heading: grid index offset and class per row.
  struct TemplateRow {
    int index_offset;
    int offset_class;
  };
  std::vector<TemplateRow> templates_[kHeadingCount];
};

}  // namespace unik
