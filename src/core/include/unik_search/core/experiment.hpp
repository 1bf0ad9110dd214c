#pragma once
// Batch experiments behind unik_sim: settings x trials, run on a thread pool,
// reported as CSV rows in a canonical order (identical for any thread count
// and for merged shards).
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include "unik_search/core/team_sim.hpp"

namespace unik {

// One experimental condition; every trial of it uses the world of
// (seed, targets, trial), so conditions with the same k share worlds.
struct ExperimentSetting {
  GridGeometry grid;
  int targets = 5;
  Policy policy = Policy::kRandom;
  std::vector<InferenceMethod> methods{InferenceMethod::kUnik};
  TeamParams team;
  SensorModel sensor;
  MethodParams method_params;
  // The world's occluders (unik_sim --trees, --terrain): scenery of this
  // many trees per hectare and terrain of this amplitude [m], drawn per trial
  // from its world's seed (gridOccluders); both 0: an open field, the
  // measurements of before. And what the agents are told of visibility.
  double tree_density_per_ha = 0.0;
  double terrain_amplitude_m = 0.0;
  AgentVisibility agent_visibility = AgentVisibility::kExact;
  double location_noise_label = -1.0;  // >= 0: written as the location_noise column
  std::string sensor_label;            // non-empty: written as the sensor column
};

struct ExperimentSpec {
  std::vector<ExperimentSetting> settings;
  int trials = 50;
  int every = 10;  // a row every `every` team measurements (plus first and held recovery, declaration, last)
  uint64_t seed = 7;
  int threads = 1;
  int shard_index = 0;  // runs trials with trial % shard_count == shard_index
  int shard_count = 1;
};

struct CsvRow {
  std::string inference;
  std::string policy;
  int agents = 0;
  int targets = 0;
  int trial = 0;
  int measurements = 0;
  int full_recovery = 0;
  // Sticky: 1 from the held-recovery measurement on (TrialTrace::heldRecovery),
  // 0 before it and in a trial never recovered at its budget; -1 (unknown) in
  // a trial that stopped at recovery before its budget, and in CSVs written
  // before the column existed.
  int held_recovery = -1;
  // Sticky: 1 from the measurement at which the team declared the search done
  // (TrialTrace::declared_at), 0 before it and in a trial that never declared
  // within its budget; -1 (unknown) in a trial that stopped at recovery
  // before its budget without declaring, and in CSVs written before the column.
  int declared = -1;
  double location_noise = -1.0;  // < 0: column absent
  std::string sensor;            // empty: column absent (no commas: a name like sigma2_0.005)
};

// Canonical order: sensor, location_noise, policy, inference, agents, targets,
// trial, measurements.
bool canonicalLess(const CsvRow& a, const CsvRow& b);

using ProgressCallback = std::function<void(int done, int total)>;

// Runs every (setting, trial[, method]) unit of the shard. Rows come back in
// canonical order.
std::vector<CsvRow> runExperiment(const ExperimentSpec& spec, const ProgressCallback& progress = {});

// Rows for one trace: every `every` measurements, at the first full
// recovery, at the held recovery (when known), at the declaration, and at the
// last measurement.
std::vector<CsvRow> traceRows(const TrialTrace& trace, int agents, int targets, int trial, int every,
                              double location_noise, const std::string& sensor_label = {});

uint64_t worldSeed(uint64_t seed, int targets, int trial);
// The occluders of a setting's trial (none for an open field): the world
// seed's scenery and terrain, clear of the targets.
TrialOcclusion trialOcclusion(const ExperimentSetting& setting, const World& world, uint64_t world_seed);

void writeCsv(std::ostream& out, const std::vector<CsvRow>& rows);
// Parses a CSV written by writeCsv (or by a build before the held_recovery or
// the declared column: those rows read -1 there); returns false with a
// message naming the line on malformed input.
bool readCsv(std::istream& in, std::vector<CsvRow>* rows, std::string* error);
// Joins shard outputs; fails on duplicated (method, setting, trial, measurements) rows.
bool mergeRows(std::vector<std::vector<CsvRow>> shards, std::vector<CsvRow>* merged,
               std::string* error);

}  // namespace unik
