#include "unik_search/core/calibration.hpp"

#include <algorithm>
#include <cmath>
#include <ostream>
#include <stdexcept>

#include "unik_search/core/planner.hpp"

namespace unik {

std::string ReliabilitySpec::validate() const {
  for (const std::string& e : {grid.validate(), sensor.validate(), filter.validate()}) {
    if (!e.empty()) return e;
  }
  if (trials < 1) return "reliability: trials must be >= 1";
  if (max_measurements < 1) return "reliability: max measurements must be >= 1";
  if (bins < 1 || bins > 1000) return "reliability: bins must be in [1, 1000]";
  return {};
}

double ReliabilityBin::standardError() const {
  if (cells == 0) return 0.0;
  const double f = frequency();
  return std::sqrt(f * (1.0 - f) / cells);
}

std::vector<ReliabilityBin> occupancyReliability(const ReliabilitySpec& spec) {
  const std::string error = spec.validate();
  if (!error.empty()) throw std::invalid_argument(error);
  std::vector<ReliabilityBin> bins(spec.bins);
  for (int b = 0; b < spec.bins; ++b) {
    bins[b].lower = static_cast<double>(b) / spec.bins;
    bins[b].upper = static_cast<double>(b + 1) / spec.bins;
  }
  const ActionSet actions(spec.grid, spec.sensor.fov);
  for (int trial = 0; trial < spec.trials; ++trial) {
    Rng rng(deriveSeed(spec.seed, static_cast<uint64_t>(trial)));
    std::vector<int> targets;
    for (int i = 0; i < spec.grid.cellCount(); ++i) {
      if (rng.uniform() < spec.filter.prior_probability) targets.push_back(i);
    }
    const World world = World::fromTargets(spec.grid, targets);
    const SimulatedSensor sensor(world, spec.sensor);
    OccupancyFilter filter(spec.grid, spec.filter);
    const int measurements = 1 + static_cast<int>(rng.uniformInt(spec.max_measurements));
    for (int t = 0; t < measurements; ++t) filter.integrate(sensor.sense(randomAction(actions, rng), 0, t, rng));
    const Eigen::VectorXd p = filter.mean();
    for (int i = 0; i < p.size(); ++i) {
      const int b = std::clamp(static_cast<int>(p[i] * spec.bins), 0, spec.bins - 1);
      bins[b].cells++;
      bins[b].targets += world.isTarget(i) ? 1 : 0;
      bins[b].probability_sum += p[i];
    }
  }
  return bins;
}

void writeReliabilityCsv(std::ostream& out, const std::vector<ReliabilityBin>& bins) {
  out << "lower,upper,cells,targets,mean_probability,frequency,standard_error\n";
  for (const ReliabilityBin& b : bins) {
    out << b.lower << ',' << b.upper << ',' << b.cells << ',' << b.targets << ',' << b.meanProbability() << ','
        << b.frequency() << ',' << b.standardError() << '\n';
  }
}

}  // namespace unik
