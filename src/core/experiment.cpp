#include "unik_search/core/experiment.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <istream>
#include <mutex>
#include <ostream>
#include <sstream>
#include <thread>
#include <tuple>

namespace unik {

namespace {
auto rowKey(const CsvRow& r) {
  return std::tie(r.sensor, r.location_noise, r.policy, r.inference, r.agents, r.targets, r.trial,
                  r.measurements);
}
}  // namespace

bool canonicalLess(const CsvRow& a, const CsvRow& b) { return rowKey(a) < rowKey(b); }

uint64_t worldSeed(uint64_t seed, int targets, int trial) {
  return deriveSeed(seed, 0x776f726c64ULL, static_cast<uint64_t>(targets), static_cast<uint64_t>(trial));
}

TrialOcclusion trialOcclusion(const ExperimentSetting& setting, const World& world, uint64_t world_seed) {
  TrialOcclusion occlusion;
  occlusion.agents = setting.agent_visibility;
  if (setting.tree_density_per_ha > 0.0 || setting.terrain_amplitude_m > 0.0) {
    occlusion.occluders = gridOccluders(world.grid, world.targets, setting.tree_density_per_ha,
                                        setting.terrain_amplitude_m, deriveSeed(world_seed, 0x5ce7e));
  }
  return occlusion;
}

std::vector<CsvRow> traceRows(const TrialTrace& trace, int agents, int targets, int trial, int every,
                              double location_noise, const std::string& sensor_label) {
  std::vector<CsvRow> rows;
  const int length = static_cast<int>(trace.recovered.size());
  const int first = trace.firstRecovery();
  const bool held_known = trace.heldRecoveryKnown();
  const int held = held_known ? trace.heldRecovery() : -1;
  const bool declaration_known = trace.declarationKnown();
  const int declared = trace.declared_at;
  for (int t = 1; t <= length; ++t) {
    if (t % every != 0 && t != first && t != held && t != declared && t != length) continue;
    CsvRow row;
    row.inference = toString(trace.method);
    row.policy = toString(trace.policy);
    row.agents = agents;
    row.targets = targets;
    row.trial = trial;
    row.measurements = t;
    row.full_recovery = trace.recovered[t - 1] ? 1 : 0;
    row.held_recovery = !held_known ? -1 : (held > 0 && t >= held ? 1 : 0);
    row.declared = !declaration_known ? -1 : (declared > 0 && t >= declared ? 1 : 0);
    row.location_noise = location_noise;
    row.sensor = sensor_label;
    rows.push_back(std::move(row));
  }
  return rows;
}

std::vector<CsvRow> runExperiment(const ExperimentSpec& spec, const ProgressCallback& progress) {
  struct Unit {
    int setting;
    int trial;
    int method;  // -1: all methods of a random-policy setting together
  };
  std::vector<Unit> units;
  for (int s = 0; s < static_cast<int>(spec.settings.size()); ++s) {
    const ExperimentSetting& setting = spec.settings[s];
    for (int trial = 0; trial < spec.trials; ++trial) {
      if (trial % spec.shard_count != spec.shard_index) continue;
      if (setting.policy == Policy::kRandom) {
        units.push_back({s, trial, -1});
      } else {
        for (int m = 0; m < static_cast<int>(setting.methods.size()); ++m) units.push_back({s, trial, m});
      }
    }
  }
  std::vector<std::vector<CsvRow>> results(units.size());
  std::atomic<size_t> next{0};
  std::atomic<int> done{0};
  std::mutex progress_mutex;
  auto worker = [&]() {
    for (size_t i = next++; i < units.size(); i = next++) {
      const Unit& unit = units[i];
      const ExperimentSetting& setting = spec.settings[unit.setting];
      const uint64_t world_seed = worldSeed(spec.seed, setting.targets, unit.trial);
      Rng world_rng(world_seed);
      const World world = World::random(setting.grid, setting.targets, world_rng);
      const TrialOcclusion occlusion = trialOcclusion(setting, world, world_seed);
      // The same stream for every setting sharing a trial: paired comparisons.
      const uint64_t trial_seed = deriveSeed(spec.seed, 0x747269616cULL, static_cast<uint64_t>(unit.trial));
      std::vector<TrialTrace> traces;
      if (unit.method < 0) {
        traces = runRandomPolicyTrial(world, setting.sensor, setting.methods, setting.method_params,
                                      setting.team, trial_seed, occlusion);
      } else {
        traces.push_back(runThompsonTrial(world, setting.sensor, setting.methods[unit.method],
                                          setting.method_params, setting.team, trial_seed, occlusion));
      }
      for (const TrialTrace& trace : traces) {
        std::vector<CsvRow> rows = traceRows(trace, setting.team.agents, setting.targets, unit.trial,
                                             spec.every, setting.location_noise_label,
                                             setting.sensor_label);
        results[i].insert(results[i].end(), rows.begin(), rows.end());
      }
      const int finished = ++done;
      if (progress) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        progress(finished, static_cast<int>(units.size()));
      }
    }
  };
  const int threads = std::max(1, std::min<int>(spec.threads, static_cast<int>(units.size())));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();

  std::vector<CsvRow> rows;
  for (auto& r : results) rows.insert(rows.end(), r.begin(), r.end());
  std::sort(rows.begin(), rows.end(), canonicalLess);
  return rows;
}

void writeCsv(std::ostream& out, const std::vector<CsvRow>& rows) {
  const bool with_noise = !rows.empty() && rows.front().location_noise >= 0.0;
  const bool with_sensor = !rows.empty() && !rows.front().sensor.empty();
  out << "inference,policy,agents,targets,trial,measurements,full_recovery,held_recovery,declared";
  if (with_noise) out << ",location_noise";
  if (with_sensor) out << ",sensor";
  out << "\n";
  char noise[32];
  for (const CsvRow& r : rows) {
    out << r.inference << ',' << r.policy << ',' << r.agents << ',' << r.targets << ',' << r.trial
        << ',' << r.measurements << ',' << r.full_recovery << ',' << r.held_recovery << ',' << r.declared;
    if (with_noise) {
      std::snprintf(noise, sizeof(noise), "%g", r.location_noise);
      out << ',' << noise;
    }
    if (with_sensor) out << ',' << r.sensor;
    out << '\n';
  }
}

namespace {
bool parseInt(const std::string& text, int* out) {
  if (text.empty() || text.size() > 10) return false;
  size_t pos = 0;
  try {
    *out = std::stoi(text, &pos);
  } catch (...) {
    return false;
  }
  return pos == text.size();
}
}  // namespace

bool readCsv(std::istream& in, std::vector<CsvRow>* rows, std::string* error) {
  std::string line;
  if (!std::getline(in, line)) {
    *error = "empty file (no header)";
    return false;
  }
  // Files written before the held_recovery or the declared column read -1 there (unknown).
  const std::string old_base = "inference,policy,agents,targets,trial,measurements,full_recovery";
  const bool with_held = line.rfind(old_base + ",held_recovery", 0) == 0;
  const std::string held_base = old_base + (with_held ? ",held_recovery" : "");
  const bool with_declared = with_held && line.rfind(held_base + ",declared", 0) == 0;
  const std::string base = held_base + (with_declared ? ",declared" : "");
  const bool with_noise = line.rfind(base + ",location_noise", 0) == 0;
  const std::string noise_part = with_noise ? ",location_noise" : "";
  const bool with_sensor = line == base + noise_part + ",sensor";
  if (!with_sensor && line != base + noise_part) {
    *error = "line 1: unexpected header '" + line + "'";
    return false;
  }
  int number = 1;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty()) continue;
    std::vector<std::string> fields;
    std::stringstream ss(line);
    std::string field;
    while (std::getline(ss, field, ',')) fields.push_back(field);
    const size_t held_fields = (with_held ? 1 : 0) + (with_declared ? 1 : 0);
    const size_t expected = 7 + held_fields + (with_noise ? 1 : 0) + (with_sensor ? 1 : 0);
    CsvRow row;
    bool ok = fields.size() == expected;
    if (ok) {
      row.inference = fields[0];
      row.policy = fields[1];
      ok = parseInt(fields[2], &row.agents) && parseInt(fields[3], &row.targets) &&
           parseInt(fields[4], &row.trial) && parseInt(fields[5], &row.measurements) &&
           parseInt(fields[6], &row.full_recovery) && (row.full_recovery == 0 || row.full_recovery == 1);
      if (ok && with_held) {
        ok = parseInt(fields[7], &row.held_recovery) && row.held_recovery >= -1 && row.held_recovery <= 1;
      }
      if (ok && with_declared) {
        ok = parseInt(fields[8], &row.declared) && row.declared >= -1 && row.declared <= 1;
      }
      InferenceMethod method;
      Policy policy;
      ok = ok && parseInferenceMethod(row.inference, &method) && parsePolicy(row.policy, &policy);
      if (ok && with_noise) {
        char* end = nullptr;
        row.location_noise = std::strtod(fields[7 + held_fields].c_str(), &end);
        ok = end && *end == '\0' && std::isfinite(row.location_noise) && row.location_noise >= 0.0;
      }
      if (ok && with_sensor) {
        row.sensor = fields.back();
        ok = !row.sensor.empty();
      }
    }
    if (!ok) {
      *error = "line " + std::to_string(number) + ": malformed row '" + line + "'";
      return false;
    }
    rows->push_back(std::move(row));
  }
  return true;
}

bool mergeRows(std::vector<std::vector<CsvRow>> shards, std::vector<CsvRow>* merged,
               std::string* error) {
  merged->clear();
  for (auto& shard : shards) merged->insert(merged->end(), shard.begin(), shard.end());
  std::sort(merged->begin(), merged->end(), canonicalLess);
  for (size_t i = 1; i < merged->size(); ++i) {
    if (!canonicalLess((*merged)[i - 1], (*merged)[i])) {
      const CsvRow& r = (*merged)[i];
      *error = "duplicate row for " + (r.sensor.empty() ? "" : r.sensor + "/") + r.inference + "/" + r.policy + " agents=" +
               std::to_string(r.agents) + " targets=" + std::to_string(r.targets) + " trial=" +
               std::to_string(r.trial) + " measurements=" + std::to_string(r.measurements) +
               " (are two inputs the same shard?)";
      return false;
    }
  }
  return true;
}

}  // namespace unik
