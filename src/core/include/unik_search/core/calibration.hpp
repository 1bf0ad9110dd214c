#pragma once
// Calibration of the occupancy filter: how often cells given probability p
// hold a target, over simulated trials (the data of a reliability diagram).
#include <iosfwd>
#include <vector>

#include "unik_search/core/occupancy.hpp"
#include "unik_search/core/sensor.hpp"

namespace unik {

struct ReliabilitySpec {
  GridGeometry grid{8, 8, 15.0};
  SensorModel sensor;     // the ground truth
  OccupancyParams filter;  // the filter; worlds are drawn from its prior
  int trials = 2000;
  int max_measurements = 60;  // each trial stops after U{1..max} random measurements
  int bins = 10;              // equal-width probability bins on [0, 1]
  uint64_t seed = 1;
  std::string validate() const;
};

struct ReliabilityBin {
  double lower = 0.0;
  double upper = 0.0;
  long long cells = 0;    // cells whose final probability fell in [lower, upper)
  long long targets = 0;  // of which held a target
  double probability_sum = 0.0;
  double meanProbability() const { return cells ? probability_sum / cells : 0.0; }
  double frequency() const { return cells ? static_cast<double>(targets) / cells : 0.0; }
  // Binomial standard error of frequency().
  double standardError() const;
};

// Each trial: every cell holds a target with the filter's prior probability
// (the Bayes-consistent case: a calibrated filter then matches frequencies),
// random actions, a uniformly drawn number of measurements; every cell's
// final probability and truth are binned. Deterministic for a seed.
std::vector<ReliabilityBin> occupancyReliability(const ReliabilitySpec& spec);

// CSV: lower,upper,cells,targets,mean_probability,frequency,standard_error
void writeReliabilityCsv(std::ostream& out, const std::vector<ReliabilityBin>& bins);

}  // namespace unik
